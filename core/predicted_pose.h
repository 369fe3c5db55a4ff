#pragma once
// A predicted pose of a missing object (search.md §1): where the object would
// be if the scene instance it was predicted from is really there. Pose
// prediction produces them; the next-best-view search looks for them.

#include <Eigen/Geometry>
#include <string>

namespace sightline::core {

struct PredictedPose {
  std::string type;
  std::string id;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  double weight = 1.0;  // confidence of the source instance
  int instance = -1;    // index of the source instance in the prediction's input
};

}  // namespace sightline::core
