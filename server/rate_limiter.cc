#include "server/rate_limiter.h"

#include <algorithm>

namespace sightline::server {

RateLimiter::RateLimiter(Options options) : options_(options) {}

double RateLimiter::Refilled(const Bucket& bucket,
                             std::chrono::steady_clock::time_point now) const {
  const double seconds = std::chrono::duration<double>(now - bucket.updated).count();
  return std::min(std::max(1.0, options_.burst),
                  bucket.tokens + std::max(0.0, seconds) * options_.per_second);
}

bool RateLimiter::Exhausted(std::string_view key, std::chrono::steady_clock::time_point now) {
  if (!enabled()) return false;
  std::lock_guard lock(mutex_);
  const auto found = buckets_.find(key);
  return found != buckets_.end() && Refilled(found->second, now) < 1.0;
}

bool RateLimiter::Admit(std::string_view key, std::chrono::steady_clock::time_point now) {
  if (!enabled()) return true;
  const double capacity = std::max(1.0, options_.burst);
  const auto refilled = [&](const Bucket& bucket) { return Refilled(bucket, now); };
  std::lock_guard lock(mutex_);
  auto found = buckets_.find(key);
  if (found == buckets_.end()) {
    if (buckets_.size() >= sweep_at_) {
      std::erase_if(buckets_,
                    [&](const auto& entry) { return refilled(entry.second) >= capacity; });
      // If most callers are busy, sweep again only when their number doubled.
      sweep_at_ = std::max(kMaxBuckets, 2 * buckets_.size());
    }
    found = buckets_.emplace(std::string(key), Bucket{capacity, now}).first;
  }
  Bucket& bucket = found->second;
  bucket.tokens = refilled(bucket);
  bucket.updated = std::max(bucket.updated, now);
  if (bucket.tokens < 1.0) return false;
  bucket.tokens -= 1.0;
  return true;
}

}  // namespace sightline::server
