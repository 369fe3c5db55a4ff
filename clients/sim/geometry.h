#pragma once
// Small geometry helpers shared by the simulator: angle units, the API's
// pose messages as Eigen values, and the robot's kinematic chain.

#include <Eigen/Geometry>
#include <cmath>

#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::sim {

constexpr double kPi = 3.14159265358979323846;
inline double Radians(double degrees) { return degrees * kPi / 180.0; }
inline double Degrees(double radians) { return radians * 180.0 / kPi; }
// Wraps an angle in radians into (-pi, pi].
inline double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

Eigen::Isometry3d ToIsometry(const v1::Pose& pose);
v1::Pose ToPose(const Eigen::Isometry3d& T);

// The mobile base with its pan/tilt head (the original robot MILD). The
// chain is the server's (docs/api.md RobotModel): base at (x, y, 0) turned
// by yaw, then base_to_pan_tilt, pan about z, tilt about -y (positive tilt
// looks up); the camera's x axis is the viewing direction.
struct RobotGeometry {
  Eigen::Vector3d base_to_pan_tilt{0.0, 0.055, 1.486};
  double pan_min_deg = -20, pan_max_deg = 20;
  double tilt_min_deg = -45, tilt_max_deg = 25;
};

// T_world_camera for a robot state (degrees, as in the API).
Eigen::Isometry3d CameraPose(const RobotGeometry& robot, const v1::RobotState& state);

}  // namespace sightline::sim
