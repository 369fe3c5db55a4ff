#include "clients/sim/robot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "clients/sim/geometry.h"

namespace sightline::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kSteps[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

// Neighbours of a cell that the base may enter; a diagonal step needs both
// cells beside it free so the path never squeezes past a corner.
template <typename Visit>
void ForEachStep(const OccupancyGrid& grid, const Cell& c, Visit visit) {
  for (const auto& s : kSteps) {
    const Cell n{c.col + s[0], c.row + s[1]};
    if (!grid.Inside(n) || !grid.Standable(n)) continue;
    const bool diagonal = s[0] != 0 && s[1] != 0;
    if (diagonal &&
        (!grid.Standable(Cell{c.col + s[0], c.row}) || !grid.Standable(Cell{c.col, c.row + s[1]})))
      continue;
    visit(n, diagonal ? std::sqrt(2.0) : 1.0);
  }
}

// Every cell on the straight segment is standable (sampled at a quarter cell).
bool LineOfSight(const OccupancyGrid& grid, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / (grid.resolution() / 4))));
  for (int i = 1; i <= samples; ++i) {
    if (!grid.Standable(Eigen::Vector2d(a + (b - a) * (static_cast<double>(i) / samples))))
      return false;
  }
  return true;
}

double Length(const std::vector<Eigen::Vector2d>& points) {
  double length = 0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

}  // namespace

std::optional<Path> PlanPath(const OccupancyGrid& grid, const Eigen::Vector2d& from,
                             const Eigen::Vector2d& to) {
  const auto start = grid.CellAt(from);
  const auto goal = grid.CellAt(to);
  if (!start || !goal || !grid.Standable(*goal)) return std::nullopt;
  const std::size_t n =
      static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height());
  std::vector<double> cost(n, kInf);
  std::vector<std::size_t> parent(n, n);
  auto heuristic = [&](const Cell& c) {  // octile distance, admissible for 8 steps
    const double dx = std::abs(c.col - goal->col), dy = std::abs(c.row - goal->row);
    return std::max(dx, dy) + (std::sqrt(2.0) - 1) * std::min(dx, dy);
  };
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[grid.Index(*start)] = 0;
  open.push({heuristic(*start), grid.Index(*start)});
  const std::size_t target = grid.Index(*goal);
  while (!open.empty()) {
    // Not a structured binding: clang 14 cannot capture one in the lambda below.
    const double f = open.top().first;
    const std::size_t index = open.top().second;
    open.pop();
    if (index == target) break;
    const Cell c = grid.CellOf(index);
    if (f - heuristic(c) > cost[index] + 1e-9) continue;  // a stale entry
    ForEachStep(grid, c, [&](const Cell& next, double step) {
      const std::size_t j = grid.Index(next);
      if (cost[index] + step < cost[j]) {
        cost[j] = cost[index] + step;
        parent[j] = index;
        open.push({cost[j] + heuristic(next), j});
      }
    });
  }
  if (cost[target] == kInf) return std::nullopt;

  std::vector<Eigen::Vector2d> cells;
  for (std::size_t i = target; i != grid.Index(*start); i = parent[i])
    cells.push_back(grid.Centre(grid.CellOf(i)));
  std::reverse(cells.begin(), cells.end());
  if (cells.empty()) cells.push_back(to);
  cells.back() = to;
  // Pull the path straight: from each kept point, go to the last point
  // still in line of sight.
  Path path;
  path.points.push_back(from);
  std::size_t i = 0;
  while (i < cells.size()) {
    std::size_t j = i;
    while (j + 1 < cells.size() && LineOfSight(grid, path.points.back(), cells[j + 1])) ++j;
    path.points.push_back(cells[j]);
    i = j + 1;
  }
  path.length = Length(path.points);
  return path;
}

std::vector<double> PathDistances(const OccupancyGrid& grid, const Eigen::Vector2d& from) {
  const std::size_t n =
      static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height());
  std::vector<double> distance(n, kInf);
  const auto start = grid.CellAt(from);
  if (!start) return distance;
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  distance[grid.Index(*start)] = 0;
  open.push({0, grid.Index(*start)});
  while (!open.empty()) {
    const double d = open.top().first;  // not a structured binding: captured below
    const std::size_t index = open.top().second;
    open.pop();
    if (d > distance[index]) continue;
    ForEachStep(grid, grid.CellOf(index), [&](const Cell& next, double step) {
      const std::size_t j = grid.Index(next);
      const double through = d + step * grid.resolution();
      if (through < distance[j]) {
        distance[j] = through;
        open.push({through, j});
      }
    });
  }
  return distance;
}

Move PlanMove(const OccupancyGrid& grid, const MotionModel& motion, const v1::RobotState& from,
              const v1::RobotState& to, int searched_types) {
  Move move;
  const auto path =
      PlanPath(grid, Eigen::Vector2d(from.x(), from.y()), Eigen::Vector2d(to.x(), to.y()));
  if (!path) return move;
  move.reachable = true;
  move.path = *path;
  move.base_rotation_deg = std::abs(Degrees(WrapAngle(Radians(to.yaw_deg() - from.yaw_deg()))));
  move.pan_tilt_deg =
      std::max(std::abs(to.pan_deg() - from.pan_deg()), std::abs(to.tilt_deg() - from.tilt_deg()));
  move.time.travel = move.path.length / motion.speed;
  move.time.turn = move.base_rotation_deg / motion.base_turn_deg_per_s;
  move.time.pan_tilt = move.pan_tilt_deg / motion.pan_tilt_deg_per_s;
  move.time.detection = motion.detection_settle_s + motion.recognition_s_per_type * searched_types;
  move.seconds = move.time.Total();
  return move;
}

}  // namespace sightline::sim
