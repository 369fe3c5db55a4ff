#include "core/learning_bounds.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace sightline::core {
namespace {

// Measured per unit, rounded up (tests/core/learning_bounds_test.cc).
constexpr double kTrackSlotBytes = 300;          // one object in one snapshot of Tracks
constexpr double kModelPoseBytes = 1000;         // a stored relation pose, compiled and written
constexpr double kPairBytes = 4096;              // a two-object recognizer of topology selection
constexpr double kPairPoseBytes = 960;           // and each of its relation poses
constexpr double kStoredObservationBytes = 200;  // an object of a snapshot as read from the store
constexpr int kBatchConfigurations = 64;         // drawn at once beside the test sets (test_set.cc)

double ObservationBytes(const Tracks& tracks) {
  double longest = 0;
  for (const Tracks::Key& key : tracks.objects)
    longest = std::max(longest, static_cast<double>(key.type.size() + key.id.size()));
  return sizeof(ObjectObservation) + longest + 32;
}

// Snapshots each pair of objects is seen together in, summed over pairs.
struct PairCounts {
  long long pairs = 0;  // seen together at least once
  long long poses = 0;  // sum of co-occurrences
};

PairCounts CountPairs(const Tracks& tracks) {
  const int n = static_cast<int>(tracks.objects.size());
  const int words = (tracks.snapshot_count + 63) / 64;
  std::vector<std::vector<uint64_t>> seen(n, std::vector<uint64_t>(words, 0));
  for (int i = 0; i < n; ++i) {
    for (int t = 0; t < tracks.snapshot_count; ++t) {
      if (tracks.poses[i][t]) seen[i][t / 64] |= uint64_t{1} << (t % 64);
    }
  }
  PairCounts counts;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      long long together = 0;
      for (int w = 0; w < words; ++w) together += std::popcount(seen[a][w] & seen[b][w]);
      counts.pairs += together > 0;
      counts.poses += together;
    }
  }
  return counts;
}

double TracksBytes(const Tracks& tracks) {
  return kTrackSlotBytes * static_cast<double>(tracks.objects.size()) * tracks.snapshot_count;
}

double SelectionBytes(const Tracks& judged, const SelectionOptions& options) {
  const double n = static_cast<double>(judged.objects.size());
  const PairCounts counts = CountPairs(judged);
  const TestSetOptions& set = options.test_set;
  const double per_set = set.invalid_target + set.valid_target;
  // Both test sets live during validation, with a batch being drawn.
  const double configurations =
      2 * per_set + kBatchConfigurations + options.evaluator.scattered_sample;
  const double test_sets = configurations * n * ObservationBytes(judged);
  const double pairs = kPairBytes * counts.pairs + kPairPoseBytes * counts.poses;
  // Rejected configurations per ordered pair and each configuration's
  // slots; the snapshots per pair.
  const double rejections = n * n * 2 * (24 + 8 * std::ceil(per_set / 64)) + per_set * n * 4;
  const double co_occurrences = n * n * 24 + 8.0 * counts.poses;
  // The bounds stage compiles the complete topology's tree.
  const double complete = kModelPoseBytes * counts.poses;
  return TracksBytes(judged) + test_sets + pairs + rejections + co_occurrences + complete;
}

// Relation poses the built model stores at most.
double ModelPoses(const Tracks& tracks, const LearnOptions& options) {
  const double n = static_cast<double>(tracks.objects.size());
  const double s = tracks.snapshot_count;
  switch (options.strategy) {
    case TopologyStrategy::kStar:
    case TopologyStrategy::kHeuristic:
      return (n - 1) * s;
    case TopologyStrategy::kExplicit:
      return static_cast<double>(options.relations.size()) * s;
    case TopologyStrategy::kComplete:
    case TopologyStrategy::kOptimized:
      return static_cast<double>(CountPairs(tracks).poses);
  }
  return 0;
}

}  // namespace

LearningFootprint EstimateLearning(const Tracks& tracks, const Tracks& judged,
                                   const LearnOptions& options) {
  const double n = static_cast<double>(tracks.objects.size());
  LearningFootprint footprint{TracksBytes(tracks) + kModelPoseBytes * ModelPoses(tracks, options),
                              "model"};
  // The heuristic trainer keeps how stable every ordered pair is.
  if (options.strategy == TopologyStrategy::kHeuristic) footprint.bytes += n * n * 40;
  if (options.strategy == TopologyStrategy::kOptimized) {
    const double selection = TracksBytes(tracks) + SelectionBytes(judged, options.selection);
    if (selection > footprint.bytes) footprint = {selection, "topology selection"};
  }
  return footprint;
}

double LoadingBytes(long long snapshots, long long objects) {
  const double slots = static_cast<double>(snapshots) * static_cast<double>(objects);
  return slots * (kStoredObservationBytes + sizeof(ObjectObservation) + kTrackSlotBytes);
}

std::string FormatBytes(double bytes) {
  char text[32];
  if (bytes >= 1e9) {
    std::snprintf(text, sizeof text, "%.1f GB", bytes / 1e9);
  } else {
    std::snprintf(text, sizeof text, "%.0f MB", std::max(1.0, bytes / 1e6));
  }
  return text;
}

}  // namespace sightline::core
