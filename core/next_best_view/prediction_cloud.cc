#include "core/next_best_view/prediction_cloud.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "core/next_best_view/view_rater.h"

namespace sightline::core {

using nbv_internal::kPi;

PredictionCloud::PredictionCloud(std::vector<PredictedPose> poses, const NormalTable& normals) {
  points_.reserve(poses.size());
  for (PredictedPose& pose : poses) {
    Point& point = points_.emplace_back();
    const auto it = normals.find(pose.type);
    if (it != normals.end()) {
      const Eigen::Matrix3d R_world_object = pose.T_world_object.linear();
      for (const Eigen::Vector3d& n_object : it->second) {
        const double norm = n_object.norm();
        if (!(norm > 0.0)) continue;  // a zero normal faces nowhere
        point.normals.push_back(R_world_object * (n_object / norm));
      }
    }
    point.omnidirectional = point.normals.empty();
    point.total_normals = static_cast<int>(point.normals.size());
    point.pose = std::move(pose);
  }
}

int PredictionCloud::Invalidate(const SearchedView& view, const CameraModel& camera,
                                double angle_deg) {
  const Eigen::Vector3d camera_position = view.T_world_camera.translation();
  const double threshold = angle_deg * kPi / 180.0;
  const double cos_threshold = std::cos(threshold);
  std::map<std::string, nbv_internal::Frustum> frusta;  // of the searched types
  for (const std::string& type : view.types)
    frusta.emplace(type, nbv_internal::Frustum::Of(camera, type));
  int deactivated = 0;
  for (Point& point : points_) {
    if (!point.active) continue;
    const auto frustum = frusta.find(point.pose.type);
    if (frustum == frusta.end()) continue;
    const Eigen::Vector3d p = point.pose.T_world_object.translation();
    if (!frustum->second.Sees(view.T_world_camera, p)) continue;
    if (point.omnidirectional) {
      point.active = false;
      ++deactivated;
      continue;
    }
    const Eigen::Vector3d offset = camera_position - p;
    const double distance = offset.norm();
    if (!(distance > 0.0)) continue;
    const Eigen::Vector3d to_camera = offset / distance;
    // g(angle, threshold) != 0 exactly when the angle is below the threshold.
    const auto facing = [&](const Eigen::Vector3d& n) { return n.dot(to_camera) > cos_threshold; };
    const auto removed = std::remove_if(point.normals.begin(), point.normals.end(), facing);
    deactivated += static_cast<int>(point.normals.end() - removed);
    point.normals.erase(removed, point.normals.end());
    if (point.normals.empty()) point.active = false;
  }
  return deactivated;
}

int PredictionCloud::ActiveCount() const {
  return static_cast<int>(
      std::count_if(points_.begin(), points_.end(), [](const Point& p) { return p.active; }));
}

std::vector<std::string> PredictionCloud::ActiveTypes() const {
  std::set<std::string> types;
  for (const Point& point : points_) {
    if (point.active) types.insert(point.pose.type);
  }
  return {types.begin(), types.end()};
}

}  // namespace sightline::core
