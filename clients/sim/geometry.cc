#include "clients/sim/geometry.h"

namespace sightline::sim {

Eigen::Isometry3d ToIsometry(const v1::Pose& pose) {
  const auto& p = pose.position();
  const auto& q = pose.orientation();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
  T.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  return T;
}

v1::Pose ToPose(const Eigen::Isometry3d& T) {
  v1::Pose pose;
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond q(T.rotation());
  pose.mutable_position()->set_x(p.x());
  pose.mutable_position()->set_y(p.y());
  pose.mutable_position()->set_z(p.z());
  pose.mutable_orientation()->set_w(q.w());
  pose.mutable_orientation()->set_x(q.x());
  pose.mutable_orientation()->set_y(q.y());
  pose.mutable_orientation()->set_z(q.z());
  return pose;
}

Eigen::Isometry3d CameraPose(const RobotGeometry& robot, const v1::RobotState& state) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(state.x(), state.y(), 0.0));
  T.rotate(Eigen::AngleAxisd(Radians(state.yaw_deg()), Eigen::Vector3d::UnitZ()));
  T.translate(robot.base_to_pan_tilt);
  T.rotate(Eigen::AngleAxisd(Radians(state.pan_deg()), Eigen::Vector3d::UnitZ()));
  T.rotate(Eigen::AngleAxisd(-Radians(state.tilt_deg()), Eigen::Vector3d::UnitY()));
  return T;
}

}  // namespace sightline::sim
