#include "core/next_best_view/view_rater.h"

#include <algorithm>
#include <cmath>

namespace sightline::core::nbv_internal {

Frustum::Frustum(const CameraModel& camera, const DetectionLimits& limits, double radius)
    : lenses_(camera.lenses),
      tan_x_(std::tan(0.5 * camera.fov_x_deg * kPi / 180.0)),
      tan_y_(std::tan(0.5 * camera.fov_y_deg * kPi / 180.0)),
      near_(limits.near + radius),
      far_(limits.far - radius),
      margin_x_(radius / std::cos(0.5 * camera.fov_x_deg * kPi / 180.0)),
      margin_y_(radius / std::cos(0.5 * camera.fov_y_deg * kPi / 180.0)) {
  if (lenses_.empty()) lenses_.push_back(Eigen::Vector3d::Zero());
}

double WrapAngle(double angle) {
  double wrapped = std::remainder(angle, 2.0 * kPi);  // [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

MotionCosts InverseMotionCosts(const RobotModel& robot, const RobotState& from,
                               const RobotState& to, double travel_sigma) {
  MotionCosts costs;
  const Eigen::Vector2d travel(to.x - from.x, to.y - from.y);
  const double distance = travel.norm();
  costs.travel_distance = distance;
  costs.base_travel = std::exp(-distance * distance / (2.0 * travel_sigma * travel_sigma));
  // The original's position tolerance: closer than this, the base only turns.
  constexpr double kSamePosition = 1e-5;
  double turned;
  if (distance <= kSamePosition) {
    turned = std::abs(WrapAngle(to.yaw - from.yaw));
  } else {
    const double heading = std::atan2(travel.y(), travel.x());
    turned = std::abs(WrapAngle(from.yaw - heading)) + std::abs(WrapAngle(to.yaw - heading));
  }
  costs.base_rotation = 1.0 - turned / (2.0 * kPi);
  const double pan_range = robot.pan_max - robot.pan_min;
  const double tilt_range = robot.tilt_max - robot.tilt_min;
  costs.pan = pan_range > 0.0 ? 1.0 - std::abs(to.pan - from.pan) / pan_range : 1.0;
  costs.tilt = tilt_range > 0.0 ? 1.0 - std::abs(to.tilt - from.tilt) / tilt_range : 1.0;
  return costs;
}

double RatingNormalizer(const NbvOptions& options) {
  return options.utility_weight + options.base_travel_weight +
         std::max(options.pan_weight, options.tilt_weight) + options.base_rotation_weight +
         options.recognition_weight;
}

ViewRating CombineRating(const NbvOptions& options, const MotionCosts& motion, double utility,
                         double utility_max, double recognition_fraction) {
  ViewRating rating;
  rating.utility = utility;
  rating.utility_max = utility_max;
  rating.utility_normalized = utility_max > 0.0 ? utility / utility_max : 0.0;
  rating.base_travel = motion.base_travel;
  rating.base_rotation = motion.base_rotation;
  rating.travel_distance = motion.travel_distance;
  rating.recognition = 1.0 - recognition_fraction;
  // The slower axis (the smaller weighted inverse cost) decides the head's cost.
  double pan_tilt_weight;
  if (options.tilt_weight * motion.tilt > options.pan_weight * motion.pan) {
    rating.pan_tilt = motion.pan;
    pan_tilt_weight = options.pan_weight;
  } else {
    rating.pan_tilt = motion.tilt;
    pan_tilt_weight = options.tilt_weight;
  }
  const double weighted = options.utility_weight * rating.utility_normalized +
                          options.base_travel_weight * rating.base_travel +
                          pan_tilt_weight * rating.pan_tilt +
                          options.base_rotation_weight * rating.base_rotation +
                          options.recognition_weight * rating.recognition;
  const double normalizer = RatingNormalizer(options);
  rating.rating = normalizer > 0.0 ? weighted / normalizer : 0.0;
  return rating;
}

}  // namespace sightline::core::nbv_internal
