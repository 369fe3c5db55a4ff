#pragma once
// The uninformed direct search (search.md §5.1: the search that "evenly
// explores the environment" when nothing better is known). An object of
// unknown type and orientation may stand wherever the environment has a
// surface; each such place is a hypothesis per horizontal direction it may
// be recognizable from. A view covers the hypotheses inside its frustum
// that it sees from within the cover angle of their direction. A robot
// plans each view on the uncovered hypotheses with the next-best-view
// rating (their utility against the cost of getting there, so near places
// come first) until no view is worth it: then every place it can reach has
// been seen from every direction it can reach.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/next_best_view/camera_model.h"
#include "core/next_best_view/next_best_view.h"
#include "core/next_best_view/occupancy_map.h"
#include "core/next_best_view/prediction_cloud.h"
#include "core/predicted_pose.h"

namespace sightline::core {

// The type hypotheses carry in a next-best-view problem. It is no object
// type: a request gives its one normal, the object frame's x axis.
inline constexpr char kDirectSearchType[] = "sightline.direct_search";

struct DirectSearchOptions {
  // Metres between places on a surface: about the width a view of the
  // original's camera (30° wide) spans at 0.5 m, so no object falls between
  // the views of two neighbouring places.
  double spacing = 0.25;
  // Over occupied map cells the surface's height is unknown: places every
  // height_step from min_height to max_height (the heights a table, shelf
  // or counter top has; an object below 0.3 m over an occupied cell is in
  // a wall, docs/sim.md). The step is about the height a view spans at
  // its middle distance (20° at 0.95 m: 0.34 m).
  double min_height = 0.45;
  double max_height = 1.6;
  double height_step = 0.35;
  // A laser map sees a table or shelf as its front edge, with unknown cells
  // behind it: unknown cells this close to an occupied one are surfaces too.
  double unknown_depth = 0.75;
  // A furniture box's top: the object's centre this far above it.
  double above_surface = 0.1;
  // Horizontal directions per place; with cover_angle 35° six directions
  // (60° apart) leave no direction farther than 65° from a covering view,
  // about the original's recognizer's 63.4° normal limit (search.md §6).
  int directions = 6;
  double cover_angle_deg = 35.0;
  // A hypothesis faces up towards a camera at view_height seen from
  // view_distance away (the original's pan/tilt pivot and the middle of
  // its 0.4-1.5 m detection range).
  double view_height = 1.486;
  double view_distance = 0.95;
  // A place with no standable cell within this horizontal distance cannot
  // be seen at all (the camera's far limit plus the pivot's offset).
  double reach = 1.6;
  double clearance = 0.55;  // of the base, as RobotModel::clearance
  // The camera's tilt limits (radians, as RobotModel's): a place a view
  // cannot look at within them is not reachable (MarkReachable).
  double tilt_min = -45.0 * 3.14159265358979323846 / 180.0;
  double tilt_max = 25.0 * 3.14159265358979323846 / 180.0;
};

// Furniture: a box turned by yaw about z, size its full extents.
struct SupportBox {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

struct DirectHypothesis {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d facing = Eigen::Vector3d::UnitX();  // unit, world: to be seen from
  int covered_by = 0;  // the view (1-based) that covered it; 0: not yet
  // False when no view can cover it (MarkReachable); a covered one is.
  bool reachable = true;
  bool covered() const { return covered_by > 0; }
};

// Hypotheses on the tops of `furniture`; without furniture, over the map's
// occupied cells (and unknown ones within unknown_depth of one) at every
// height of the options. A place gets the
// directions it can be seen from: those with a standable cell within reach
// inside the cover angle (none: the place is left out). In map order,
// directions innermost.
std::vector<DirectHypothesis> DirectHypotheses(const OccupancyMap& map,
                                               const std::vector<SupportBox>& furniture,
                                               const DirectSearchOptions& options);

// Marks as unreachable the hypotheses no camera can cover: none at the
// view height over a standable cell within reach, looking at the
// hypothesis (its tilt clamped to the limits), holds it (CameraModel::Sees with
// the radius of kDirectSearchType in `camera`) within the cover angle. The
// next-best-view's views are a subset of these, so what is left uncovered
// when no view is worth it beyond these is what its sampling cannot frame.
void MarkReachable(std::vector<DirectHypothesis>& hypotheses, const OccupancyMap& map,
                   const CameraModel& camera, const DirectSearchOptions& options);

// Marks the uncovered hypotheses a camera at T_world_camera covers: inside
// every lens frustum with the camera's object radius of kDirectSearchType
// around them (CameraModel::Sees), and facing the camera within the cover
// angle. `view` (1-based) is kept as covered_by. Returns how many.
int CoverHypotheses(std::vector<DirectHypothesis>& hypotheses,
                    const Eigen::Isometry3d& T_world_camera, const CameraModel& camera,
                    const DirectSearchOptions& options, int view);

// The uncovered hypotheses as poses of kDirectSearchType whose x axis is
// their facing, for a next-best-view problem.
std::vector<PredictedPose> UncoveredPoses(const std::vector<DirectHypothesis>& hypotheses);

// The normals of kDirectSearchType: its x axis.
NormalTable DirectSearchNormals();

// `base` for planning on hypotheses: a hypothesis is valued and ruled out
// within the cover angle (as CoverHypotheses), and any view that covers one
// is worth taking (min utility 0.001; one seen at the edge of the frustum or
// of the detection range is worth about 0.01), so the search ends only when
// nothing coverable is left.
NbvOptions DirectSearchNbvOptions(NbvOptions base, const DirectSearchOptions& options);

// The radius a view must hold around a hypothesis: the largest of `types`'
// object radii in `camera` (0 for a type without one), so that a view that
// covers a place frames the largest sought object there; at most the
// largest sphere the camera holds at the middle of its range across its
// narrower field of view (0.165 m for the original's 20° at 0.95 m), or a
// placemat could be covered nowhere. (The median, 0 in the lab where the
// markers have no box, let views cover the cupboard's shelf with the deep
// plate half outside their frustum.)
double DirectSearchRadius(const CameraModel& camera, const std::vector<std::string>& types);

// Of the reachable hypotheses only (DirectHypothesis::reachable): how much
// of the space the robot can see it has seen.
struct DirectSearchProgress {
  int hypotheses = 0;  // reachable
  int covered = 0;
  int unreachable = 0;  // hypotheses left out of the counts
  // Places (positions) seen from at least one direction, of the places with
  // a reachable hypothesis.
  int places = 0;
  int places_seen = 0;
  double ShareSeen() const { return places == 0 ? 1.0 : static_cast<double>(places_seen) / places; }
};
DirectSearchProgress Progress(const std::vector<DirectHypothesis>& hypotheses);

}  // namespace sightline::core
