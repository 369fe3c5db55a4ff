#include "core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace sightline::core {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceWhateverTheThreads) {
  for (int threads : {1, 2, 5}) {
    for (int count : {0, 1, 3, 1000}) {
      std::vector<std::atomic<int>> runs(count);
      ParallelFor(count, threads, [&](int i) { ++runs[i]; });
      for (int i = 0; i < count; ++i) EXPECT_EQ(runs[i].load(), 1) << threads << " " << count;
    }
  }
}

// Recognition keeps its scratch memory per thread, which pays only if the
// threads outlive one loop.
TEST(ParallelFor, KeepsItsThreadsFromLoopToLoop) {
  std::atomic<int> fresh_threads{0};
  for (int loop = 0; loop < 200; ++loop) {
    ParallelFor(8, 3, [&](int) {
      thread_local bool seen = false;
      if (!seen) {
        seen = true;
        ++fresh_threads;
      }
      // Long enough for the helpers to take part.
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    });
  }
  EXPECT_GE(fresh_threads.load(), 2);  // the helpers did work
  // The caller and the kept helpers (loops of other tests in this process
  // may have started a few more, none asks for 8), not two for each loop.
  EXPECT_LE(fresh_threads.load(), 8);
}

TEST(ParallelFor, NestedAndConcurrentLoopsFinish) {
  std::atomic<int> total{0};
  auto outer = [&] { ParallelFor(6, 2, [&](int) { ParallelFor(10, 2, [&](int) { ++total; }); }); };
  std::vector<std::jthread> callers;
  for (int c = 0; c < 4; ++c) callers.emplace_back(outer);
  callers.clear();
  EXPECT_EQ(total.load(), 4 * 6 * 10);
}

}  // namespace
}  // namespace sightline::core
