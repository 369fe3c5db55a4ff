#pragma once
// Test configurations for judging a relation topology (ism.md §8.2): one
// object at a demonstrated pose, every other object placed through its
// demonstrated relation to it in an independently drawn snapshot. Each
// relation to the reference is plausible on its own; whether the whole
// arrangement is, the complete topology decides.

#include <cstdint>
#include <functional>
#include <vector>

#include "core/scene_object.h"
#include "core/scene_recognizer.h"
#include "core/tracks.h"

namespace sightline::core {

struct TestSetOptions {
  // Drawing stops once both are found (or at max_draws).
  int invalid_target = 1000;  // invalid ones kept (to count false positives)
  int valid_target = 100;     // valid ones kept (to count false negatives)
  int max_draws = 5000;       // give up drawing after this many (a rigid scene has no invalid ones)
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
  // Valid ones that are demonstrated snapshots: where drawing finds too few
  // valid mixtures (groups moving independently), the demonstrations fill
  // the valid set up to its target.
  int demonstrated = 0;
};

// Whether a drawn configuration is valid; called from several threads.
using Labeller = std::function<bool(const std::vector<ObjectObservation>&)>;

// `is_valid` says what the complete topology says of the same tracks. The
// result depends on the options (seed included) alone, not on `threads`.
// `progress` hears the share of invalid configurations found after every
// batch; returning false stops drawing (the set is then incomplete).
TestSet GenerateTestSet(const Tracks& tracks, const Labeller& is_valid,
                        const TestSetOptions& options, int threads,
                        const std::function<bool(double)>& progress = {});
// Labelled by the complete topology's recognizer itself, compiled for
// judging (SceneRecognizer).
TestSet GenerateTestSet(const Tracks& tracks, const SceneRecognizer& complete,
                        const TestSetOptions& options, int threads,
                        const std::function<bool(double)>& progress = {});

// `count` arrangements of the scene's own objects that are not the scene:
// each a valid configuration of `set` (in turn) with a seeded half of its
// objects moved 0.3–1 m in a random horizontal direction and turned about
// the vertical. A deployed model is asked about every scene it shares
// object types with, and what such arrangements cost it is not what its
// own near-valid test configurations cost. Empty without valid ones.
std::vector<TestConfiguration> ScatteredConfigurations(const TestSet& set, int count,
                                                       uint64_t seed);

// Whether `recognizer` finds an instance of at least `threshold` confidence.
bool Accepts(const SceneRecognizer& recognizer, const std::vector<ObjectObservation>& objects,
             double threshold, long long& work);

}  // namespace sightline::core
