#pragma once
// Whether the store answers, as a probe run off the request threads sees
// it (the model watch runs one every second), so /readyz never waits on the
// store itself: a store that hangs counts as not answering once a probe has
// been under way longer than the patience.

#include <chrono>
#include <mutex>
#include <optional>
#include <string>

namespace sightline::server {

class StoreHealth {
 public:
  explicit StoreHealth(std::chrono::milliseconds patience) : patience_(patience) {}

  void ProbeStarted() {
    std::lock_guard lock(mutex_);
    in_flight_since_ = std::chrono::steady_clock::now();
  }
  // `problem`: why the store does not serve, empty if it does.
  void ProbeEnded(std::optional<std::string> problem) {
    std::lock_guard lock(mutex_);
    in_flight_since_.reset();
    problem_ = std::move(problem);
  }

  // Empty while the store answers; else why not.
  std::optional<std::string> Problem() const {
    std::lock_guard lock(mutex_);
    if (in_flight_since_) {
      const auto waited = std::chrono::steady_clock::now() - *in_flight_since_;
      if (waited > patience_) {
        return "the store has not answered for " +
               std::to_string(std::chrono::duration_cast<std::chrono::seconds>(waited).count()) +
               " s";
      }
    }
    return problem_;
  }

 private:
  const std::chrono::milliseconds patience_;
  mutable std::mutex mutex_;
  std::optional<std::chrono::steady_clock::time_point> in_flight_since_;
  std::optional<std::string> problem_ = "the store has not been probed yet";
};

}  // namespace sightline::server
