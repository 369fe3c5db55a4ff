#pragma once
// The observations Sightline reasons about: localized objects, snapshots of a
// scene variation, and demonstrations of a scene category.

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace sightline::core {

// How an object type's orientation can be observed.
enum class Symmetry {
  kNone,       // full 6-DoF orientation
  kAxial,      // spin about `axis` (object frame) is unobservable: cups, plates
  kSpherical,  // no orientation at all
};

struct ObjectSymmetry {
  Symmetry symmetry = Symmetry::kNone;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();  // object frame, unit length
};

inline bool IsSymmetric(const ObjectSymmetry& s) { return s.symmetry != Symmetry::kNone; }

// Symmetry per object type; types not listed have none.
using SymmetryTable = std::map<std::string, ObjectSymmetry>;

// One localized object: T_world_object plus its class and instance id.
struct ObjectObservation {
  std::string type;
  std::string id;  // "" matches any id
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double confidence = 1.0;
};

// The objects of one scene variation at one moment; an unseen object is absent.
struct Snapshot {
  std::vector<ObjectObservation> objects;
};

struct Demonstration {
  std::string category;
  std::vector<Snapshot> snapshots;
};

// Builds T_world_object from a position and a (w, x, y, z) quaternion; the
// quaternion is normalized.
Eigen::Isometry3d MakePose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);

}  // namespace sightline::core
