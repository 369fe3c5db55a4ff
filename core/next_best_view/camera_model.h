#pragma once
// What a camera sees (search.md §2.1): one frustum per lens, x forward,
// y spanning the horizontal and z the vertical field of view. A point is
// seen only if it is inside the frustum of every lens (the original's stereo
// pair is intersected). A type with an object radius is seen only if the
// whole sphere of that radius around its pose is inside: a recognizer needs
// the whole object in the image, and a prediction ruled out by a view that
// held only its centre would be lost (beyond the original, which tests the
// centre).

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace sightline::core {

struct DetectionLimits {
  double near = 0.4;  // metres along the viewing axis
  double far = 1.5;
};

struct CameraModel {
  double fov_x_deg = 30.0;  // full angles
  double fov_y_deg = 20.0;
  DetectionLimits limits;  // for types without an entry in type_limits
  // Lens positions in the camera frame; the original's stereo pair.
  std::vector<Eigen::Vector3d> lenses = {{0.0, -0.067, 0.04}, {0.0, 0.086, 0.04}};
  std::map<std::string, DetectionLimits> type_limits;
  std::map<std::string, double> object_radius;  // metres, per type; 0 if absent
  std::map<std::string, double> recognition_seconds;  // per type; default_recognition_seconds else
  double default_recognition_seconds = 3.0;

  const DetectionLimits& LimitsFor(const std::string& type) const;
  double RecognitionSeconds(const std::string& type) const;
  double RadiusFor(const std::string& type) const;

  // True if p_world (with the object radius of `type` around it) is inside
  // every lens frustum of a camera at T_world_camera, with the near/far
  // limits of `type`.
  bool Sees(const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d& p_world,
            const std::string& type) const;
};

}  // namespace sightline::core
