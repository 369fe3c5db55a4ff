#pragma once
// The predicted poses a next-best-view search looks for, each with the
// world-frame normals from which its type is recognizable (search.md §2.3).
// Searching a view rules a prediction out only for the directions that view
// would have recognized it from (search.md §4): those normals are
// deactivated, the others still attract views from other sides.

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "core/next_best_view/camera_model.h"
#include "core/predicted_pose.h"

namespace sightline::core {

// Object-frame unit normals per type. A type without an entry (or with an
// empty list) is recognizable from every direction.
using NormalTable = std::map<std::string, std::vector<Eigen::Vector3d>>;

struct SearchedView {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<std::string> types;  // the types searched there
};

class PredictionCloud {
 public:
  struct Point {
    PredictedPose pose;
    std::vector<Eigen::Vector3d> normals;  // world frame; active ones only
    bool omnidirectional = false;          // no normals known: visible from anywhere
    bool active = true;                    // false once ruled out
    int total_normals = 0;
  };

  PredictionCloud(std::vector<PredictedPose> poses, const NormalTable& normals);

  // Deactivates, for every active point of a searched type inside the
  // view's frustum, the normals within `angle_deg` of the direction to the
  // camera (an omnidirectional point is ruled out entirely). Returns how
  // many normals (points, for omnidirectional ones) were deactivated.
  int Invalidate(const SearchedView& view, const CameraModel& camera, double angle_deg);

  const std::vector<Point>& points() const { return points_; }
  int ActiveCount() const;
  // The distinct types among the active points, sorted.
  std::vector<std::string> ActiveTypes() const;

 private:
  std::vector<Point> points_;
};

}  // namespace sightline::core
