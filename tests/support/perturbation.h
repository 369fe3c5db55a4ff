#pragma once
// What a robot's detector does to a scene's objects, for tests and benchmarks:
// noise on every pose, a rigid move of the whole scene, unrelated clutter, and
// one object put where the scene never had it. Seeded by the caller's
// generator, so every run measures the same input.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/scene_object.h"

namespace sightline::testing {

inline Eigen::Vector3d RandomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> gaussian;
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(gaussian(rng), gaussian(rng), gaussian(rng));
  } while (v.norm() < 1e-9);
  return v.normalized();
}

// Gaussian noise of `position_m` on each coordinate, and a rotation about a
// uniformly random axis by a Gaussian angle of `angle_deg`: the detector
// noise model of docs/api.md ("Tolerances").
inline std::vector<core::ObjectObservation> WithDetectorNoise(
    std::vector<core::ObjectObservation> objects, double position_m, double angle_deg,
    std::mt19937& rng) {
  std::normal_distribution<double> position(0.0, position_m);
  std::normal_distribution<double> angle(0.0, angle_deg * std::numbers::pi / 180.0);
  for (core::ObjectObservation& o : objects) {
    const Eigen::Vector3d shift(position(rng), position(rng), position(rng));
    const Eigen::AngleAxisd turn(angle(rng), RandomUnitVector(rng));
    o.pose.translation() += shift;
    o.pose.linear() = (turn.toRotationMatrix() * o.pose.linear()).eval();
  }
  return objects;
}

// The whole scene turned by `yaw` about the vertical through the origin,
// then moved by `shift`: what the same arrangement is elsewhere in a room.
inline std::vector<core::ObjectObservation> RigidlyMoved(
    std::vector<core::ObjectObservation> objects, double yaw, const Eigen::Vector3d& shift) {
  const Eigen::Isometry3d move =
      Eigen::Translation3d(shift) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  for (core::ObjectObservation& o : objects) o.pose = move * o.pose;
  return objects;
}

// `objects` with `count` objects of `types` around them, spread over a
// 3 m x 3 m x 1 m box at uniformly random orientations and shuffled in:
// detectors report objects in no particular order.
inline std::vector<core::ObjectObservation> WithClutter(
    std::vector<core::ObjectObservation> objects, const std::vector<std::string>& types, int count,
    std::mt19937& rng) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& o : objects) centre += o.pose.translation();
  if (!objects.empty()) centre /= static_cast<double>(objects.size());
  std::uniform_real_distribution<double> horizontal(-1.5, 1.5);
  std::uniform_real_distribution<double> vertical(-0.5, 0.5);
  std::normal_distribution<double> gaussian;
  for (int i = 0; i < count && !types.empty(); ++i) {
    core::ObjectObservation clutter;
    clutter.type = types[static_cast<size_t>(i) % types.size()];
    clutter.id = "clutter" + std::to_string(i);
    const Eigen::Vector3d position =
        centre + Eigen::Vector3d(horizontal(rng), horizontal(rng), vertical(rng));
    // Normalized 4-D Gaussian: a uniformly distributed rotation.
    const Eigen::Quaterniond orientation(gaussian(rng), gaussian(rng), gaussian(rng),
                                         gaussian(rng));
    clutter.pose = core::MakePose(position, orientation);
    objects.push_back(std::move(clutter));
  }
  std::shuffle(objects.begin(), objects.end(), rng);
  return objects;
}

// `pose` moved horizontally by `distance` metres in a random direction.
inline Eigen::Isometry3d Displaced(Eigen::Isometry3d pose, double distance, std::mt19937& rng) {
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  const double h = heading(rng);
  pose.translation() += distance * Eigen::Vector3d(std::cos(h), std::sin(h), 0.0);
  return pose;
}

// `pose` turned in place by `angle` radians about `axis` (world frame).
inline Eigen::Isometry3d Turned(Eigen::Isometry3d pose, double angle, const Eigen::Vector3d& axis) {
  pose.linear() =
      (Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * pose.linear()).eval();
  return pose;
}

// What a detector that reports only types sees in a room of many copies
// of one arrangement (a canteen of laid tables): `copies` copies of
// `objects`, each turned about the vertical at random and standing on a
// square grid `spacing` metres apart, without instance ids, shuffled.
inline std::vector<core::ObjectObservation> Crowd(
    const std::vector<core::ObjectObservation>& objects, int copies, double spacing,
    std::mt19937& rng) {
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(copies))));
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const core::ObjectObservation& o : objects) centre += o.pose.translation();
  centre /= std::max<double>(1.0, static_cast<double>(objects.size()));
  const std::vector<core::ObjectObservation> centred =
      RigidlyMoved(objects, 0.0, -Eigen::Vector3d(centre.x(), centre.y(), 0.0));
  std::vector<core::ObjectObservation> crowd;
  for (int c = 0; c < copies; ++c) {
    const Eigen::Vector3d at(spacing * (c % side), spacing * (c / side), 0.0);
    for (core::ObjectObservation& o : RigidlyMoved(centred, heading(rng), at)) {
      o.id.clear();
      crowd.push_back(std::move(o));
    }
  }
  std::shuffle(crowd.begin(), crowd.end(), rng);
  return crowd;
}

}  // namespace sightline::testing
