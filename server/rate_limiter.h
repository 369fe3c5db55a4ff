#pragma once
// Per-caller request rate: a token bucket for each key (a token id). A
// bucket holds up to `burst` requests and refills at `per_second`; a request
// that finds it empty is refused. Time is passed in, so tests need no clock.

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

namespace sightline::server {

class RateLimiter {
 public:
  struct Options {
    double per_second = 0.0;  // 0: no limit
    double burst = 0.0;       // bucket size; below 1 counts as 1
  };

  explicit RateLimiter(Options options);

  // True if `key` may make a request at `now` (and counts it).
  bool Admit(std::string_view key, std::chrono::steady_clock::time_point now);
  // True if Admit would refuse `key` at `now`; counts nothing.
  bool Exhausted(std::string_view key, std::chrono::steady_clock::time_point now);

  bool enabled() const { return options_.per_second > 0.0; }
  const Options& options() const { return options_; }

 private:
  struct Bucket {
    double tokens;
    std::chrono::steady_clock::time_point updated;
  };

  double Refilled(const Bucket& bucket, std::chrono::steady_clock::time_point now) const;

  // Beyond this many callers, the buckets that have refilled are dropped: a
  // full bucket is what a new caller gets anyway, so only memory is saved.
  static constexpr std::size_t kMaxBuckets = 10000;

  const Options options_;
  std::mutex mutex_;
  std::map<std::string, Bucket, std::less<>> buckets_;  // guarded by mutex_
  std::size_t sweep_at_ = kMaxBuckets;                  // guarded by mutex_
};

}  // namespace sightline::server
