#pragma once
// Where the objects of a scene stood while it was demonstrated: the
// original's informed direct search (search.md §5.2) looks there first, and
// again once no prediction is worth a view. Demonstrations recorded in the
// environment's frame make these places meaningful; they are a prior, not a
// prediction from what was found.

#include <cstddef>
#include <string>
#include <vector>

#include "core/predicted_pose.h"
#include "core/scene_object.h"

namespace sightline::core {

// Per object (type, id) of a category, its demonstrated poses in recording
// order (an object absent from a snapshot adds nothing).
struct DemonstratedObject {
  std::string type;
  std::string id;
  std::vector<Eigen::Isometry3d> poses;
};

std::vector<DemonstratedObject> DemonstratedObjects(const std::vector<Snapshot>& snapshots);

// Up to `budget` poses spread evenly over the objects not in `found` (same
// type and id; an empty found id matches any), each object's share taken at
// even steps through its recording. Weight 1; instance -1, as no recognized
// instance stands behind them.
std::vector<PredictedPose> DemonstratedPlaces(const std::vector<DemonstratedObject>& objects,
                                              const std::vector<ObjectObservation>& found,
                                              std::size_t budget);

}  // namespace sightline::core
