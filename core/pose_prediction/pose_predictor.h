#pragma once
// Pose prediction (search.md §1): where the missing objects of partially
// recognized scenes should be. Instances are drawn in proportion to their
// confidence; for each missing object of a drawn instance the ISM tree is
// walked from the instance's reference down to the object's shallowest
// leaf, composing at every edge one demonstrated relation drawn at random.
// The walk starts at the deepest recognized sub-scene on the way; where its
// reference was not observed, the observed objects place it through their
// own demonstrated relations. The spread of the predictions is the spread
// of the demonstrations.

#include <cstdint>
#include <vector>

#include "core/predicted_pose.h"
#include "core/scene_instance.h"
#include "core/scene_model.h"
#include "core/scene_object.h"

namespace sightline::core {

// Recognized instances per category that predict when a caller names no
// number (PredictPoses, search sessions): a few, since the best one may be
// a wrong match of few objects.
inline constexpr int kPredictingInstances = 3;

struct PredictionOptions {
  int pose_budget = 1000;  // predicted poses over all instances and objects
  int draws = 20;          // instances drawn (with replacement) by confidence
  std::uint64_t seed = 1;  // same seed and inputs: same poses
};

// A recognized instance (a root instance of Recognize) and its model.
struct PredictionSource {
  const SceneModel* model = nullptr;
  SceneInstance instance;
};

struct PredictionSummary {
  int instances_drawn = 0;  // distinct sources that predicted
  int missing_objects = 0;  // distinct (source, object) pairs predicted
};

// Predicted poses of every model object of the sources that is not among
// `found` (matched by type and id; an observation without id stands for any
// id of its type). `found` are the objects the sources were recognized
// among: their matched input indices refer to it. PredictedPose::instance indexes `sources`.
// Sources without a missing object or with zero confidence do not predict; with none left the
// result is empty. At most options.pose_budget poses; each drawn instance gets an equal share,
// split evenly over its missing objects.
std::vector<PredictedPose> PredictPoses(const std::vector<PredictionSource>& sources,
                                        const std::vector<ObjectObservation>& found,
                                        const PredictionOptions& options,
                                        PredictionSummary* summary = nullptr);

}  // namespace sightline::core
