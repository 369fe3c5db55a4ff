#pragma once
// The uninformed search's views: a grid of standable base positions (every
// `spacing` metres, each nudged onto the nearest standable cell within half
// a spacing), reachable from the start, each with `headings` base headings
// and at each heading every tilt of `tilts_deg` in turn. Positions are
// visited nearest first by path distance; at a position the headings sweep
// round from the current one.

#include <optional>
#include <vector>

#include "clients/sim/occupancy_grid.h"
#include "sightline/v1/recognition.pb.h"

namespace sightline::sim {

struct CoverageOptions {
  double spacing = 1.0;  // m
  int headings = 8;      // every 45°
  // With a 20° vertical field of view these rows see from about 55° below
  // the horizon to 5° above: tables, low shelves and cupboard tops alike.
  std::vector<double> tilts_deg = {-45, -25, -5};
};

class CoveragePlan {
 public:
  CoveragePlan(const OccupancyGrid& grid, const v1::RobotState& start,
               CoverageOptions options = {});

  // The next view from the robot's current state; nullopt when every view
  // has been taken.
  std::optional<v1::RobotState> Next(const v1::RobotState& current);

  std::size_t positions() const { return positions_.size(); }
  // Views not yet handed out.
  std::size_t remaining() const;

 private:
  struct Position {
    double x = 0, y = 0;
    int views_left = 0;  // headings x tilts
    double next_heading_deg = 0;
  };
  int ViewsPerPosition() const;

  const OccupancyGrid& grid_;
  CoverageOptions options_;
  std::vector<Position> positions_;
  int current_ = -1;  // the position being swept, -1: none
};

}  // namespace sightline::sim
