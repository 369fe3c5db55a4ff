#pragma once
// Next-best-view estimation (search.md §2-§3): among robot states on a
// hexagonal grid of standable positions and golden-angle camera
// orientations, the view (and the object types to search in it) that best
// trades the expected finds against driving, turning and recognition time.
// The grid is refined around the best view until its rating settles.
//
// Differences from the original (asr_next_best_view), on purpose:
// - Z, the sum of weights dividing the rating, is utility + base travel +
//   max(pan, tilt) + rotation + recognition = 216 with the defaults; the
//   original's is 214 (its pan/tilt weight is still -1 when Z is summed).
//   Only the epsilon test of the refinement sees the difference.
// - The searched types of a view are chosen in closed form (a type is
//   searched iff its normalized utility outweighs its recognition time),
//   which is the original's power-set maximum without enumerating it; the
//   utility normalizer U_max is the largest all-types utility among the
//   step's candidates.
// - A view is found only if its utility exceeds min_utility; the original
//   moves to its best view anyway (with a warning).
// - The base must stand on a cell at least RobotModel::clearance from
//   obstacles (the original: inflated costmap below 40).
// - Predictions' confidence weights do not scale utility (the original's
//   default: intermediate-object weighting off).

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/next_best_view/camera_model.h"
#include "core/next_best_view/occupancy_map.h"
#include "core/next_best_view/prediction_cloud.h"
#include "core/next_best_view/robot_model.h"

namespace sightline::core {

struct NbvOptions {
  double utility_weight = 60.0;
  double base_travel_weight = 135.0;
  double base_rotation_weight = 10.0;
  double pan_weight = 1.0;
  double tilt_weight = 1.0;
  double recognition_weight = 10.0;
  double travel_sigma = 2.0;  // metres
  double grid_radius = 0.15;  // metres, hexagon radius of the first grid
  int orientations = 384;     // sphere samples
  // Orientations added at each tilt limit, at evenly spaced headings
  // (every 5°): the sphere samples only a few headings there.
  int limit_tilt_headings = 72;
  double epsilon = 0.01;  // rating change that ends refinement
  int max_iterations = 20;
  double normal_angle_deg = 45.0;  // orientation utility falls to 0 here
  double min_utility = 0.1;        // a view must exceed this utility
  int threads = 1;                 // candidate rating in parallel; <= 0: all cores
};

// How a view scores. Cost terms are inverse costs in [0, 1]; 1 is free.
struct ViewRating {
  double utility = 0.0;             // unweighted, unnormalized
  double utility_normalized = 0.0;  // utility / the best utility of the step
  double base_travel = 0.0;
  double base_rotation = 0.0;
  double pan_tilt = 0.0;
  double recognition = 0.0;
  double rating = 0.0;           // weighted sum / sum of weights
  double travel_distance = 0.0;  // metres
  double utility_max = 0.0;      // the normalizer of `utility`
};

struct NbvResult {
  bool found = false;
  // Why nothing was found; starts "no view is worth it: " when no reachable
  // view's utility exceeds min_utility (including none at all).
  std::string reason;
  RobotState robot;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<std::string> types;  // to search in the view, sorted
  ViewRating rating;
  int covered_poses = 0;  // active predictions of `types` the view sees
  int iterations = 0;
  long long candidates = 0;  // views rated over all iterations
};

struct NbvProblem {
  const PredictionCloud* cloud = nullptr;
  const OccupancyMap* map = nullptr;
  RobotModel robot;
  CameraModel camera;
  RobotState current;  // costs are relative to this state
};

// Deterministic: the same inputs give the same result for any thread count.
// problem.cloud and problem.map must be set.
NbvResult NextBestView(const NbvProblem& problem, const NbvOptions& options);

// The rating `options` gives a view taken from `state` searching `types`,
// the step's best utility being `utility_max` (<= 0: its own utility); for
// comparing a given view (e.g. another planner's) with ours. `types` not
// among the cloud's active types add neither utility nor recognition time.
// With utility_max = NbvResult::rating.utility_max and the result's state
// and types it reproduces the result's rating.
ViewRating RateView(const NbvProblem& problem, const NbvOptions& options, const RobotState& state,
                    const std::vector<std::string>& types, double utility_max);

}  // namespace sightline::core
