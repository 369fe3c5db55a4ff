#pragma once
// Runs body(i) for i in [0, count) on up to `threads` threads (the caller
// is one of them). Each index runs exactly once; which thread runs it is not
// defined, so bodies write to their own slot.
//
// The other threads are the process's helpers, started on first use and
// kept: a learning job asks for thousands of short loops, and a fresh
// thread per loop paid its start and, worse, faulted in afresh the scratch
// memory recognition keeps per thread (bench/RESULTS.md, issue 17).

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>

namespace sightline::core {
namespace detail {

// Runs `task` on one of the process's helper threads, of which there are
// at least `helpers` afterwards. Tasks run in the order posted.
void PostToHelper(std::function<void()> task, int helpers);

}  // namespace detail

template <typename Body>
void ParallelFor(int count, int threads, const Body& body) {
  const int workers = std::clamp(threads, 1, std::max(1, count));
  if (workers == 1) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
  // A helper may start only after the caller has run every index and
  // returned; it then sees nothing left and touches only this shared state.
  struct Loop {
    std::atomic<int> next{0};
    std::mutex mutex;
    std::condition_variable idle;
    int active = 0;
  };
  const auto loop = std::make_shared<Loop>();
  auto drain = [&body, count](Loop& l) {
    for (int i = l.next++; i < count; i = l.next++) body(i);
  };
  for (int w = 1; w < workers; ++w) {
    detail::PostToHelper(
        [loop, drain, count] {
          {
            std::lock_guard lock(loop->mutex);
            if (loop->next.load() >= count) return;
            ++loop->active;
          }
          drain(*loop);
          std::lock_guard lock(loop->mutex);
          if (--loop->active == 0) loop->idle.notify_all();
        },
        workers - 1);
  }
  drain(*loop);
  std::unique_lock lock(loop->mutex);
  loop->idle.wait(lock, [&] { return loop->active == 0; });
}

}  // namespace sightline::core
