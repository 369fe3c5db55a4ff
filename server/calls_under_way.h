#pragma once
// The calls a handler is running now, so a shutdown can tell when the last
// has answered: gRPC's own Shutdown also waits for every client to close
// its connection, which a C++ client between calls does not do until it
// next reads from it, and so would hold every shutdown to its deadline.

#include <chrono>
#include <condition_variable>
#include <mutex>

namespace sightline::server {

class CallsUnderWay {
 public:
  // Counts one call for its lifetime.
  class Scope {
   public:
    explicit Scope(CallsUnderWay& calls) : calls_(calls) { calls_.Enter(); }
    ~Scope() { calls_.Leave(); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    CallsUnderWay& calls_;
  };

  // True once no call is under way, false if `deadline` came first.
  bool WaitIdle(std::chrono::system_clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    return idle_.wait_until(lock, deadline, [&] { return count_ == 0; });
  }

 private:
  void Enter() {
    std::lock_guard lock(mutex_);
    ++count_;
  }
  void Leave() {
    std::lock_guard lock(mutex_);
    if (--count_ == 0) idle_.notify_all();
  }

  std::mutex mutex_;
  std::condition_variable idle_;
  int count_ = 0;
};

}  // namespace sightline::server
