#pragma once
// A mobile base (x, y, yaw) carrying a pan/tilt head that carries the camera
// (search.md §2.2). Forward kinematics:
//   T_world_camera = T(x, y, 0) · Rz(yaw) · T(base_to_pan_tilt) · Rz(pan)
//                    · Ry(-tilt) · T(pan_tilt_to_camera)
// so a positive tilt looks up and the camera's x axis is its viewing axis.

#include <Eigen/Geometry>
#include <optional>

namespace sightline::core {

struct RobotState {
  double x = 0.0;  // metres
  double y = 0.0;
  double yaw = 0.0;  // radians
  double pan = 0.0;
  double tilt = 0.0;
};

struct RobotModel {
  double pan_min = -20.0 * EIGEN_PI / 180.0;  // radians
  double pan_max = 20.0 * EIGEN_PI / 180.0;
  double tilt_min = -45.0 * EIGEN_PI / 180.0;
  double tilt_max = 25.0 * EIGEN_PI / 180.0;
  Eigen::Vector3d base_to_pan_tilt{0.0, 0.0, 1.486};
  Eigen::Vector3d pan_tilt_to_camera = Eigen::Vector3d::Zero();
  double clearance = 0.55;  // metres from occupied cells, for the base centre

  Eigen::Isometry3d CameraPose(const RobotState& state) const;

  // A state whose camera looks along `heading` (world yaw of the viewing
  // axis) at elevation `tilt`, with the pan/tilt pivot at `pivot_xy`;
  // nullopt if the tilt is outside the limits. Of the yaw/pan splits the
  // limits allow, the one turning the base least from `current`'s heading
  // towards the travel direction is taken.
  std::optional<RobotState> Reach(const Eigen::Vector2d& pivot_xy, double heading, double tilt,
                                  const RobotState& current) const;

  // The state that brings the camera closest to T_world_camera (its
  // viewing direction exactly, when the tilt is reachable); used to rate a
  // view given as a camera pose.
  std::optional<RobotState> ReachCameraPose(const Eigen::Isometry3d& T_world_camera,
                                            const RobotState& current) const;
};

}  // namespace sightline::core
