#pragma once
// Test configurations for judging a relation topology (ism.md §8.2): one
// object at a demonstrated pose, every other object placed through its
// demonstrated relation to it in an independently drawn snapshot. Each
// relation to the reference is plausible on its own; whether the whole
// arrangement is, the complete topology decides.

#include <cstdint>
#include <vector>

#include "core/scene_object.h"
#include "core/scene_recognizer.h"
#include "core/tracks.h"

namespace sightline::core {

struct TestSetOptions {
  int invalid_target = 100;  // stop drawing once this many invalid ones are found
  int valid_target = 50;     // valid ones kept (to count false negatives)
  int max_draws = 4000;      // give up drawing after this many
  double confidence_threshold = 0.99;  // complete-topology confidence that makes one valid
  uint64_t seed = 1;
};

struct TestConfiguration {
  std::vector<ObjectObservation> objects;
  int reference_object = 0;  // the track placed at its demonstrated pose
};

struct TestSet {
  std::vector<TestConfiguration> valid;
  std::vector<TestConfiguration> invalid;
  int draws = 0;
};

// `complete` is the complete topology's recognizer for the same tracks. The
// result depends on the options (seed included) alone, not on `threads`.
TestSet GenerateTestSet(const Tracks& tracks, const SceneRecognizer& complete,
                        const TestSetOptions& options, int threads);

// The confidence of the best instance `recognizer` finds, 0 if none.
double BestConfidence(const SceneRecognizer& recognizer,
                      const std::vector<ObjectObservation>& objects, long long& work);

}  // namespace sightline::core
