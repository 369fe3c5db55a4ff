#include "clients/sim/coverage_plan.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "clients/sim/geometry.h"
#include "clients/sim/robot.h"

namespace sightline::sim {
namespace {

// The standable cell nearest to p within `radius`, if any.
std::optional<Eigen::Vector2d> NearestStandable(const OccupancyGrid& grid, const Eigen::Vector2d& p,
                                                double radius) {
  const auto centre = grid.CellAt(p);
  if (!centre) return std::nullopt;
  const int reach = static_cast<int>(radius / grid.resolution());
  std::optional<Eigen::Vector2d> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      const Cell c{centre->col + dc, centre->row + dr};
      if (!grid.Inside(c) || !grid.Standable(c)) continue;
      const double d = (grid.Centre(c) - p).norm();
      if (d <= radius && d < best_distance) {
        best_distance = d;
        best = grid.Centre(c);
      }
    }
  }
  return best;
}

}  // namespace

CoveragePlan::CoveragePlan(const OccupancyGrid& grid, const v1::RobotState& start,
                           CoverageOptions options)
    : grid_(grid), options_(std::move(options)) {
  if (options_.tilts_deg.empty()) throw std::invalid_argument("coverage: no tilt given");
  const std::vector<double> reachable = PathDistances(grid, Eigen::Vector2d(start.x(), start.y()));
  // The map's corners in the world give the grid's extent.
  Eigen::Vector2d lo = grid.Centre({0, 0}), hi = lo;
  for (const Cell c : {Cell{grid.width() - 1, 0}, Cell{0, grid.height() - 1},
                       Cell{grid.width() - 1, grid.height() - 1}}) {
    lo = lo.cwiseMin(grid.Centre(c));
    hi = hi.cwiseMax(grid.Centre(c));
  }
  const double s = options_.spacing;
  for (double y = std::floor(lo.y() / s) * s + s / 2; y <= hi.y(); y += s) {
    for (double x = std::floor(lo.x() / s) * s + s / 2; x <= hi.x(); x += s) {
      const auto p = NearestStandable(grid, Eigen::Vector2d(x, y), s / 2);
      if (!p) continue;
      const auto cell = grid.CellAt(*p);
      if (!cell || !std::isfinite(reachable[grid.Index(*cell)])) continue;
      positions_.push_back({p->x(), p->y(), ViewsPerPosition(), 0.0});
    }
  }
}

int CoveragePlan::ViewsPerPosition() const {
  return options_.headings * static_cast<int>(options_.tilts_deg.size());
}

std::size_t CoveragePlan::remaining() const {
  std::size_t views = 0;
  for (const Position& p : positions_) views += static_cast<std::size_t>(p.views_left);
  return views;
}

std::optional<v1::RobotState> CoveragePlan::Next(const v1::RobotState& current) {
  if (current_ < 0 || positions_[static_cast<std::size_t>(current_)].views_left == 0) {
    const std::vector<double> distance =
        PathDistances(grid_, Eigen::Vector2d(current.x(), current.y()));
    current_ = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < positions_.size(); ++i) {
      if (positions_[i].views_left == 0) continue;
      const auto cell = grid_.CellAt(Eigen::Vector2d(positions_[i].x, positions_[i].y));
      const double d = cell ? distance[grid_.Index(*cell)] : best;
      if (d < best) {
        best = d;
        current_ = static_cast<int>(i);
      }
    }
    if (current_ < 0) return std::nullopt;
    // Start the sweep at the heading nearest to where the robot faces now.
    const double step = 360.0 / options_.headings;
    positions_[static_cast<std::size_t>(current_)].next_heading_deg =
        std::round(current.yaw_deg() / step) * step;
  }
  Position& position = positions_[static_cast<std::size_t>(current_)];
  v1::RobotState view;
  view.set_x(position.x);
  view.set_y(position.y);
  view.set_yaw_deg(Degrees(WrapAngle(Radians(position.next_heading_deg))));
  view.set_pan_deg(0);
  const int tilts = static_cast<int>(options_.tilts_deg.size());
  const int taken = ViewsPerPosition() - position.views_left;
  view.set_tilt_deg(options_.tilts_deg[static_cast<std::size_t>(taken % tilts)]);
  if (taken % tilts == tilts - 1) position.next_heading_deg += 360.0 / options_.headings;
  --position.views_left;
  return view;
}

}  // namespace sightline::sim
