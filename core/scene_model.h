#pragma once
// A learned scene category model: an ISM tree over the category's objects.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/relation_topology.h"
#include "core/scene_object.h"

namespace sightline::core {

// One object of the category ("model slot"): a distinct (type, id).
struct SceneObject {
  std::string type;
  std::string id;
  ObjectSymmetry symmetry;
};

// One member of an ISM: a leaf object, or a sub-scene (child ISM) that the
// parent sees as one object at the pose of the child's reference frame.
struct IsmMember {
  int object = -1;   // the leaf object, or the reference object of sub_ism
  int sub_ism = -1;  // >= 0 for a sub-scene
  // T_reference_member for every demonstrated co-occurrence, where
  // "reference" is the ISM's reference frame (see Ism::anchor_object).
  std::vector<Eigen::Isometry3d> relations;

  bool is_sub_scene() const { return sub_ism >= 0; }
};

// One star-shaped Implicit Shape Model of the tree.
struct Ism {
  std::string name;
  int reference_object = 0;
  // For a rotationally symmetric reference, its spin is fixed by the
  // direction to this object (the preferred anchor; others stand in when it
  // was not seen), so the frame turns with the scene. -1 otherwise.
  int anchor_object = -1;
  int parent = -1;     // -1 for the root
  int leaf_count = 0;  // leaf slots in this subtree (an object may fill several)
  std::vector<IsmMember> members;
};

// How far a detector's pose estimates are off: the standard deviation of
// each position coordinate and of the angle of the rotation error (about any
// axis). The default is a typical model-based or marker detector at a
// searching robot's distances.
struct DetectorNoise {
  double position_m = 0.02;
  double angle_deg = 4.0;
};

// Geometric tolerances of recognition (docs/api.md, "Tolerances"). Unless
// fixed here, they are derived per comparison from the detector's noise, the
// distance between the two objects compared (an error in the reference's
// orientation moves a far member more) and the spread of the demonstrated
// relations.
struct RecognitionParameters {
  DetectorNoise detector_noise;
  // Fixed tolerances instead of derived ones: an acceptance radius of
  // sqrt(3)/2 of bin_size in metres and max_angle_deg; 0 for derived.
  double bin_size = 0.0;
  double max_angle_deg = 0.0;
};

struct SceneModel {
  std::string category;
  std::vector<SceneObject> objects;
  RelationTopology topology;
  std::vector<Ism> isms;  // isms[0] is the root; children after parents
  RecognitionParameters parameters;

  int TreeHeight() const;
  long long StoredRelationCount() const;
};

}  // namespace sightline::core
