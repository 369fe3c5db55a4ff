#pragma once
// Runs body(i) for i in [0, count) on up to `threads` threads (the caller
// is one of them). Each index runs exactly once; which thread runs it is not
// defined, so bodies write to their own slot.

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace sightline::core {

template <typename Body>
void ParallelFor(int count, int threads, const Body& body) {
  const int workers = std::clamp(threads, 1, std::max(1, count));
  if (workers == 1) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
  std::atomic<int> next{0};
  auto drain = [&] {
    for (int i = next++; i < count; i = next++) body(i);
  };
  std::vector<std::jthread> helpers;
  for (int w = 1; w < workers; ++w) helpers.emplace_back(drain);
  drain();
}

}  // namespace sightline::core
