#pragma once
// The pieces of a view's rating (search.md §2.1, §2.4-§2.6), shared by the
// candidate search and RateView so both score a view identically.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "core/next_best_view/camera_model.h"
#include "core/next_best_view/next_best_view.h"
#include "core/next_best_view/robot_model.h"

namespace sightline::core::nbv_internal {

// Pi as a double (Eigen's EIGEN_PI is a long double and drags long-double
// trigonometry into double code).
inline constexpr double kPi = 3.14159265358979323846;

// g(delta, delta_max) = 0.5 + 0.5 cos(pi delta / delta_max) below delta_max,
// else 0: 1 at 0, 0.5 half way, 0 at the threshold.
// Evaluated as cos^2(pi/2 * delta / delta_max) with a Taylor polynomial of
// cos on [0, pi/2] (error below 1e-12): it runs millions of times per
// search and libm's cos dominated the profile.
inline double CosineFalloff(double delta, double delta_max) {
  if (!(delta < delta_max) || delta_max <= 0.0) return 0.0;
  if (delta <= 0.0) return 1.0;
  const double x = 0.5 * kPi * delta / delta_max;  // [0, pi/2)
  const double t = x * x;
  // cos x = sum (-1)^k x^2k / (2k)!, k = 0..9, in Horner form.
  double c = -1.0 / 6402373705728000.0;  // -1/18!
  c = c * t + 1.0 / 20922789888000.0;    // 1/16!
  c = c * t - 1.0 / 87178291200.0;       // -1/14!
  c = c * t + 1.0 / 479001600.0;         // 1/12!
  c = c * t - 1.0 / 3628800.0;           // -1/10!
  c = c * t + 1.0 / 40320.0;             // 1/8!
  c = c * t - 1.0 / 720.0;               // -1/6!
  c = c * t + 1.0 / 24.0;                // 1/4!
  c = c * t - 0.5;                       // -1/2!
  c = c * t + 1.0;
  return c * c;
}

// The lens frusta of a camera for one type's detection limits, tested in the
// camera frame (x forward).
class Frustum {
 public:
  // radius: the sphere around a point that must be inside (0: the point).
  Frustum(const CameraModel& camera, const DetectionLimits& limits, double radius);

  // `type`'s frustum in `camera`: its detection limits and object radius.
  static Frustum Of(const CameraModel& camera, const std::string& type) {
    return Frustum(camera, camera.LimitsFor(type), camera.RadiusFor(type));
  }

  // CameraModel::Sees, for many points: build once, test each.
  bool Sees(const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d& p_world) const {
    return Contains(T_world_camera.linear().transpose() * (p_world - T_world_camera.translation()));
  }

  // p_camera = R^T (p_world - camera position).
  bool Contains(const Eigen::Vector3d& p_camera) const {
    for (const Eigen::Vector3d& lens : lenses_) {
      const Eigen::Vector3d l = p_camera - lens;
      if (l.x() < near_ || l.x() > far_) return false;
      if (std::abs(l.y()) > l.x() * tan_x_ - margin_x_ ||
          std::abs(l.z()) > l.x() * tan_y_ - margin_y_)
        return false;
    }
    return true;
  }

 private:
  std::vector<Eigen::Vector3d> lenses_;  // a single lens at the origin if the model has none
  double tan_x_;
  double tan_y_;
  double near_;  // the limits moved inwards by the radius
  double far_;
  double margin_x_;  // radius / cos(half angle): the radius across a side plane
  double margin_y_;
};

// How well a point's recognizable directions face the camera:
// max over normals of g(angle(n, to_camera), threshold); 1 for an
// omnidirectional point. to_camera is the unit vector point -> camera.
inline double OrientationUtility(const std::vector<Eigen::Vector3d>& normals, bool omnidirectional,
                                 const Eigen::Vector3d& to_camera, double threshold_rad) {
  if (omnidirectional) return 1.0;
  double best_cos = -2.0;
  for (const Eigen::Vector3d& n : normals) best_cos = std::max(best_cos, n.dot(to_camera));
  if (best_cos <= std::cos(threshold_rad)) return 0.0;
  return CosineFalloff(std::acos(std::min(best_cos, 1.0)), threshold_rad);
}

// 1 at mid-depth between the near and far limits, 0 at either.
inline double ProximityUtility(double depth, const DetectionLimits& limits) {
  const double mid = 0.5 * (limits.near + limits.far);
  const double half = 0.5 * (limits.far - limits.near);
  return CosineFalloff(std::abs(depth - mid), half);
}

// The angle (radians) beyond which a point off the viewing axis is worth
// nothing: half the smaller field of view.
inline double SideThreshold(const CameraModel& camera) {
  return 0.5 * std::min(camera.fov_x_deg, camera.fov_y_deg) * kPi / 180.0;
}

// Inverse motion costs of going from `from` to `to`, each in [0, 1].
struct MotionCosts {
  double base_travel = 1.0;
  double base_rotation = 1.0;
  double pan = 1.0;
  double tilt = 1.0;
  double travel_distance = 0.0;
};
MotionCosts InverseMotionCosts(const RobotModel& robot, const RobotState& from,
                               const RobotState& to, double travel_sigma);

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle);

// Z: the sum of the weights, with the slower pan/tilt axis counted once.
// The original computes it while its pan/tilt weight is still -1, giving
// 214 with the default weights instead of our 216; Z is a constant, so only
// the epsilon test of the refinement sees the difference.
double RatingNormalizer(const NbvOptions& options);

// The rating of a view with motion costs `motion`, unweighted utility
// `utility` normalized by `utility_max` (> 0), and searched types costing
// `recognition_fraction` of all types' recognition time.
ViewRating CombineRating(const NbvOptions& options, const MotionCosts& motion, double utility,
                         double utility_max, double recognition_fraction);

}  // namespace sightline::core::nbv_internal
