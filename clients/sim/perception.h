#pragma once
// Simulated object localization: the rule of asr_fake_object_recognition
// (search.md §6). An object is seen by a lens when all corners of its
// bounding box are inside the lens's frustum and, if its type has normals,
// one of them faces the lens (0.5 + 0.5 cos 2θ > 0.2, θ < 90°); it is
// detected when either lens of the stereo pair sees it.

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "clients/sim/world.h"

namespace sightline::sim {

struct PerceptionOptions {
  double sigma_position = 0;  // m, Gaussian per axis on the reported pose
  double sigma_angle = 0;     // rad, per axis: q <- Rx Ry Rz q
  double miss_probability = 0;
  // A step beyond the original: the line of sight from a lens to the
  // object's centre must not cross a furniture box (except the ones the
  // object stands on or in).
  bool occlusion = false;
  std::uint64_t seed = 1;
};

struct Detection {
  const WorldObject* object = nullptr;        // ground truth
  Eigen::Isometry3d T_world_object_reported;  // with noise, if any
};

// True when one lens (T_world_lens) sees the object by corners and normals.
bool LensSees(const Eigen::Isometry3d& T_world_lens, const Camera& camera, const TypeModel& model,
              const Eigen::Isometry3d& T_world_object);

class Perception {
 public:
  Perception(const Environment& env, PerceptionOptions options = {});

  // Noise-free visibility of one object from a camera pose (either lens;
  // occlusion if enabled).
  bool Visible(const Eigen::Isometry3d& T_world_camera, const WorldObject& object) const;

  // The objects of the searched types that are detected, with noise and
  // misses drawn from the seeded generator.
  std::vector<Detection> Detect(const Eigen::Isometry3d& T_world_camera,
                                const std::vector<std::string>& searched_types,
                                const std::vector<WorldObject>& objects);

 private:
  bool Occluded(const Eigen::Vector3d& lens, const WorldObject& object) const;

  const Environment& env_;
  PerceptionOptions options_;
  std::mt19937_64 random_;
};

}  // namespace sightline::sim
