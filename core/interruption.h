#pragma once
// When long work gives up: its caller asked it to (a cancelled job, a
// shutdown) or its deadline passed. A value, cheap to copy into the
// options of every stage and cheap to ask in every inner loop.

#include <chrono>
#include <stop_token>

namespace sightline::core {

class Interruption {
 public:
  using Clock = std::chrono::steady_clock;

  Interruption() = default;
  Interruption(std::stop_token stop, Clock::time_point deadline)
      : stop_(std::move(stop)), deadline_(deadline) {}

  bool Stopped() const { return stop_.stop_requested(); }
  bool Expired() const {
    return deadline_ != Clock::time_point::max() && Clock::now() >= deadline_;
  }
  bool Interrupted() const { return Stopped() || Expired(); }
  // Seconds until the deadline (negative once passed); +inf without one.
  double SecondsLeft() const;
  // The same caller, and the earlier of the two deadlines.
  Interruption Until(Clock::time_point deadline) const;

 private:
  std::stop_token stop_;
  Clock::time_point deadline_ = Clock::time_point::max();
};

}  // namespace sightline::core
