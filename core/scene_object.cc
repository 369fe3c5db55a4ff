#include "core/scene_object.h"

namespace sightline::core {

Eigen::Isometry3d MakePose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = orientation.normalized().toRotationMatrix();
  pose.translation() = position;
  return pose;
}

}  // namespace sightline::core
