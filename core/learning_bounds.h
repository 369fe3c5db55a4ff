#pragma once
// What learning a category holds in memory at its peak, estimated from the
// category's size before the stage starts: a job that would not fit its
// limit is refused up front instead of taking the host down. The figures
// are upper bounds measured on this code (tests/core/learning_bounds_test
// checks them against a child process's peak).

#include <string>

#include "core/learner.h"
#include "core/tracks.h"

namespace sightline::core {

struct LearningFootprint {
  double bytes = 0.0;
  std::string stage;  // the stage that holds the most: "model", "topology selection"
};

// Learning `tracks` with `options`: the model built from every snapshot
// and, for kOptimized, the selection's test sets and pair recognizers over
// `judged` (the snapshots it selects on, Thinned).
LearningFootprint EstimateLearning(const Tracks& tracks, const Tracks& judged,
                                   const LearnOptions& options);

// Reading `snapshots` snapshots of at most `objects` distinct objects: the
// stored records, the snapshots and their tracks.
double LoadingBytes(long long snapshots, long long objects);

// "1.5 GB", "320 MB": for messages.
std::string FormatBytes(double bytes);

}  // namespace sightline::core
