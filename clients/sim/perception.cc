#include "clients/sim/perception.h"

#include <algorithm>
#include <cmath>

namespace sightline::sim {
namespace {

constexpr double kRatingThreshold = 0.2;  // fake_object_recognition params.yaml

bool InFrustum(const Eigen::Vector3d& p_lens, const Camera& camera) {
  const double x = p_lens.x();
  return x >= camera.near && x <= camera.far &&
         std::abs(p_lens.y()) <= x * std::tan(Radians(camera.fov_x_deg) / 2) &&
         std::abs(p_lens.z()) <= x * std::tan(Radians(camera.fov_y_deg) / 2);
}

// Does the segment a→b cross the box? Slab test in the box's frame.
bool SegmentHitsBox(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box& box) {
  const Eigen::Vector3d p = box.ToLocal(a);
  const Eigen::Vector3d d = box.ToLocal(b) - p;
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 3; ++k) {
    const double half = box.size[k] / 2;
    if (std::abs(d[k]) < 1e-12) {
      if (std::abs(p[k]) > half) return false;
      continue;
    }
    double lo = (-half - p[k]) / d[k], hi = (half - p[k]) / d[k];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

bool LensSees(const Eigen::Isometry3d& T_world_lens, const Camera& camera, const TypeModel& model,
              const Eigen::Isometry3d& T_world_object) {
  const Eigen::Isometry3d T_lens_object = T_world_lens.inverse(Eigen::Isometry) * T_world_object;
  const std::vector<Eigen::Vector3d> centre_only = {Eigen::Vector3d::Zero()};
  const auto& corners = model.corners.empty() ? centre_only : model.corners;
  for (const Eigen::Vector3d& c : corners)
    if (!InFrustum(T_lens_object * c, camera)) return false;
  if (model.normals.empty()) return true;
  const Eigen::Vector3d to_lens = -T_lens_object.translation().normalized();
  for (const Eigen::Vector3d& n : model.normals) {
    const double cosine = std::clamp((T_lens_object.linear() * n).dot(to_lens), -1.0, 1.0);
    const double angle = std::acos(cosine);
    if (angle < kPi / 2 && 0.5 + 0.5 * std::cos(2 * angle) > kRatingThreshold) return true;
  }
  return false;
}

Perception::Perception(const Environment& env, PerceptionOptions options)
    : env_(env), options_(options), random_(options.seed) {}

bool Perception::Occluded(const Eigen::Vector3d& lens, const WorldObject& object) const {
  const Eigen::Vector3d centre = object.T_world_object.translation();
  for (const Box& box : env_.furniture) {
    // The box the object stands on (its top just below the centre) or in
    // (a shelf) does not hide it.
    const Eigen::Vector3d local = box.ToLocal(centre);
    const bool over_footprint =
        std::abs(local.x()) <= box.size.x() / 2 && std::abs(local.y()) <= box.size.y() / 2;
    if (over_footprint && local.z() >= -box.size.z() / 2) continue;
    if (SegmentHitsBox(lens, centre, box)) return true;
  }
  return false;
}

bool Perception::Visible(const Eigen::Isometry3d& T_world_camera, const WorldObject& object) const {
  const auto type = env_.types.find(object.type);
  if (type == env_.types.end()) return false;
  for (const Eigen::Vector3d& offset : env_.camera.lenses) {
    const Eigen::Isometry3d T_world_lens = T_world_camera * Eigen::Translation3d(offset);
    if (!LensSees(T_world_lens, env_.camera, type->second, object.T_world_object)) continue;
    if (options_.occlusion && Occluded(T_world_lens.translation(), object)) continue;
    return true;
  }
  return false;
}

std::vector<Detection> Perception::Detect(const Eigen::Isometry3d& T_world_camera,
                                          const std::vector<std::string>& searched_types,
                                          const std::vector<WorldObject>& objects) {
  std::vector<Detection> detections;
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> chance(0.0, 1.0);
  for (const WorldObject& object : objects) {
    if (std::find(searched_types.begin(), searched_types.end(), object.type) ==
        searched_types.end())
      continue;
    if (!Visible(T_world_camera, object)) continue;
    if (options_.miss_probability > 0 && chance(random_) < options_.miss_probability) continue;
    Detection detection{&object, object.T_world_object};
    if (options_.sigma_position > 0) {
      detection.T_world_object_reported.translation() +=
          options_.sigma_position * Eigen::Vector3d(unit(random_), unit(random_), unit(random_));
    }
    if (options_.sigma_angle > 0) {
      const double ex = options_.sigma_angle * unit(random_);
      const double ey = options_.sigma_angle * unit(random_);
      const double ez = options_.sigma_angle * unit(random_);
      const Eigen::Matrix3d noise = (Eigen::AngleAxisd(ex, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(ey, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(ez, Eigen::Vector3d::UnitZ()))
                                        .toRotationMatrix();
      detection.T_world_object_reported.linear() = noise * object.T_world_object.linear();
    }
    detections.push_back(detection);
  }
  return detections;
}

}  // namespace sightline::sim
