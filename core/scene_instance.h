#pragma once
// What recognition finds: occurrences of a scene category (or of one of its
// sub-scenes) among the objects a robot has localized.

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace sightline::core {

struct MatchedObject {
  int model_object = 0;  // index into SceneModel::objects
  int input_index = 0;   // index into the recognized objects
};

struct SceneInstance {
  std::string category;
  std::string ism;  // the ISM's name; the category for a whole scene
  // [0, 1]: the mean over the ISM's objects of the share of each object's
  // leaf slots explained; for a correctly placed subset of the objects, the
  // share of the objects present, whatever the topology.
  double confidence = 0.0;
  double coverage = 0.0;  // model objects found / model objects of the ISM's subtree
  Eigen::Isometry3d reference_pose = Eigen::Isometry3d::Identity();
  std::vector<MatchedObject> matched;  // one entry per model object found
  std::vector<int> missing;            // model objects of the subtree not found
  std::vector<SceneInstance> sub_instances;
};

}  // namespace sightline::core
