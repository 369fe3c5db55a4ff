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
  std::string ism;          // the ISM's name; the category for a whole scene
  double confidence = 0.0;  // share of the ISM's leaf slots explained, [0, 1]
  double coverage = 0.0;    // model objects found / model objects of the ISM's subtree
  Eigen::Isometry3d reference_pose = Eigen::Isometry3d::Identity();
  std::vector<MatchedObject> matched;  // one entry per model object found
  std::vector<int> missing;            // model objects of the subtree not found
  std::vector<SceneInstance> sub_instances;
};

}  // namespace sightline::core
