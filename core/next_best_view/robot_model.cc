#include "core/next_best_view/robot_model.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/next_best_view/view_rater.h"

namespace sightline::core {
namespace {

using nbv_internal::kPi;
using nbv_internal::WrapAngle;

double NormalizeYaw(double yaw) {
  double normalized = std::fmod(yaw, 2.0 * kPi);
  if (normalized < 0.0) normalized += 2.0 * kPi;
  if (normalized >= 2.0 * kPi) normalized = 0.0;
  return normalized;
}

// The camera's orientation for a world heading and a tilt (roll 0).
Eigen::Matrix3d HeadRotation(double heading, double tilt) {
  return (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

}  // namespace

Eigen::Isometry3d RobotModel::CameraPose(const RobotState& state) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(state.x, state.y, 0.0));
  T.rotate(Eigen::AngleAxisd(state.yaw, Eigen::Vector3d::UnitZ()));
  T.translate(base_to_pan_tilt);
  T.rotate(Eigen::AngleAxisd(state.pan, Eigen::Vector3d::UnitZ()));
  T.rotate(Eigen::AngleAxisd(-state.tilt, Eigen::Vector3d::UnitY()));
  T.translate(pan_tilt_to_camera);
  return T;
}

std::optional<RobotState> RobotModel::Reach(const Eigen::Vector2d& pivot_xy, double heading,
                                            double tilt, const RobotState& current) const {
  constexpr double kTolerance = 1e-9;
  if (!(tilt >= tilt_min - kTolerance && tilt <= tilt_max + kTolerance)) return std::nullopt;
  tilt = std::clamp(tilt, tilt_min, tilt_max);
  const Eigen::Vector2d offset = base_to_pan_tilt.head<2>();
  const Eigen::Vector2d current_xy(current.x, current.y);
  auto base_for = [&](double pan) {
    return Eigen::Vector2d(pivot_xy - Eigen::Rotation2Dd(heading - pan) * offset);
  };
  // What the base turns in total for a pan (search.md §2.5 rotation cost).
  auto turned = [&](double pan, double* wanted_yaw) {
    const double yaw = heading - pan;
    const Eigen::Vector2d travel = base_for(pan) - current_xy;
    if (travel.norm() <= 1e-5) {
      *wanted_yaw = current.yaw;
      return std::abs(WrapAngle(yaw - current.yaw));
    }
    const double direction = std::atan2(travel.y(), travel.x());
    *wanted_yaw = direction;
    return std::abs(WrapAngle(current.yaw - direction)) + std::abs(WrapAngle(yaw - direction));
  };
  auto clamp_pan = [&](double pan) { return std::clamp(WrapAngle(pan), pan_min, pan_max); };

  // The base yaw that turns least faces the travel direction; the travel
  // direction depends (slightly, through the pivot's offset on the base) on
  // the split itself, so iterate towards the fixed point and keep the best
  // of its iterates and the pan limits.
  double best_pan = clamp_pan(heading - current.yaw);
  double wanted_yaw = 0.0;
  double best_turn = turned(best_pan, &wanted_yaw);
  std::array<double, 6> candidates{};
  int count = 0;
  double pan = best_pan;
  for (int i = 0; i < 4; ++i) {
    pan = clamp_pan(heading - wanted_yaw);
    candidates[static_cast<std::size_t>(count++)] = pan;
    turned(pan, &wanted_yaw);
  }
  candidates[static_cast<std::size_t>(count++)] = pan_min;
  candidates[static_cast<std::size_t>(count++)] = pan_max;
  for (int i = 0; i < count; ++i) {
    double unused = 0.0;
    const double turn = turned(candidates[static_cast<std::size_t>(i)], &unused);
    if (turn < best_turn - 1e-12) {
      best_turn = turn;
      best_pan = candidates[static_cast<std::size_t>(i)];
    }
  }

  RobotState state;
  const Eigen::Vector2d base = base_for(best_pan);
  state.x = base.x();
  state.y = base.y();
  state.yaw = NormalizeYaw(heading - best_pan);
  state.pan = best_pan;
  state.tilt = tilt;
  return state;
}

std::optional<RobotState> RobotModel::ReachCameraPose(const Eigen::Isometry3d& T_world_camera,
                                                      const RobotState& current) const {
  const Eigen::Vector3d axis = T_world_camera.linear() * Eigen::Vector3d::UnitX();
  const double horizontal = axis.head<2>().norm();
  const double heading =
      horizontal > 1e-9 ? std::atan2(axis.y(), axis.x()) : current.yaw + current.pan;
  const double tilt = std::clamp(std::atan2(axis.z(), horizontal), tilt_min, tilt_max);
  // yaw + pan = heading whatever the split, so the pivot follows from the
  // camera position alone.
  const Eigen::Vector3d pivot =
      T_world_camera.translation() - HeadRotation(heading, tilt) * pan_tilt_to_camera;
  return Reach(pivot.head<2>(), heading, tilt, current);
}

}  // namespace sightline::core
