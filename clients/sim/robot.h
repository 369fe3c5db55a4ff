#pragma once
// The robot's base and head in the simulation: paths through free map
// cells (A* on the occupancy grid, then shortened along lines of sight)
// and the simulated time of a move (docs/sim.md).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "clients/sim/occupancy_grid.h"
#include "sightline/v1/recognition.pb.h"

namespace sightline::sim {

struct Path {
  std::vector<Eigen::Vector2d> points;  // from start to goal
  double length = 0;                    // metres
};

// The shortest 8-connected path from `from` to `to` over standable cells,
// without cutting corners, shortened where a straight line stays on
// standable cells. The start cell need not be standable (a robot placed too
// close to a wall may drive away from it); the goal must be. nullopt: the
// goal is not standable, outside the map, or not connected to the start.
std::optional<Path> PlanPath(const OccupancyGrid& grid, const Eigen::Vector2d& from,
                             const Eigen::Vector2d& to);

// Path distances (metres, 8-connected grid steps) from `from` to every cell,
// infinity where unreachable; the start cell may be unstandable as above.
std::vector<double> PathDistances(const OccupancyGrid& grid, const Eigen::Vector2d& from);

// The simulated robot's speeds (docs/sim.md). The detection times are the
// original's (search.md §5.4: object_detection.py waits 2 s for the
// recognizers, then speedFactorRecognizer = 3 s per searched type); the
// data holds no speed of the original's base or pan/tilt unit, so those
// are ours: a careful indoor base and a slow pan/tilt unit.
struct MotionModel {
  double speed = 0.3;  // m/s
  double base_turn_deg_per_s = 45;
  double pan_tilt_deg_per_s = 60;     // pan and tilt move at once
  double detection_settle_s = 2;      // search.md §5.4, per view
  double recognition_s_per_type = 3;  // search.md §5.4 (speedFactorRecognizer)
};

// Where a view's simulated seconds go.
struct ViewTime {
  double travel = 0;
  double turn = 0;
  double pan_tilt = 0;
  double detection = 0;  // settling plus recognition of every searched type
  double Total() const { return travel + turn + pan_tilt + detection; }
  ViewTime& operator+=(const ViewTime& o) {
    travel += o.travel;
    turn += o.turn;
    pan_tilt += o.pan_tilt;
    detection += o.detection;
    return *this;
  }
};

struct Move {
  bool reachable = false;
  Path path;
  double base_rotation_deg = 0;
  double pan_tilt_deg = 0;  // max(|Δpan|, |Δtilt|)
  ViewTime time;
  double seconds = 0;  // time.Total()
};

// Plans the move from `from` to `to` and the time of the view there
// (searching `searched_types` types). Unreachable: reachable false, time 0.
Move PlanMove(const OccupancyGrid& grid, const MotionModel& motion, const v1::RobotState& from,
              const v1::RobotState& to, int searched_types);

}  // namespace sightline::sim
