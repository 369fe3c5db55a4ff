#include "core/next_best_view/camera_model.h"

#include <cmath>

#include "core/next_best_view/view_rater.h"

namespace sightline::core {

const DetectionLimits& CameraModel::LimitsFor(const std::string& type) const {
  const auto it = type_limits.find(type);
  return it != type_limits.end() ? it->second : limits;
}

double CameraModel::RecognitionSeconds(const std::string& type) const {
  const auto it = recognition_seconds.find(type);
  return it != recognition_seconds.end() ? it->second : default_recognition_seconds;
}

double CameraModel::RadiusFor(const std::string& type) const {
  const auto it = object_radius.find(type);
  return it != object_radius.end() ? it->second : 0.0;
}

bool CameraModel::Sees(const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d& p_world,
                       const std::string& type) const {
  return nbv_internal::Frustum::Of(*this, type).Sees(T_world_camera, p_world);
}

}  // namespace sightline::core
