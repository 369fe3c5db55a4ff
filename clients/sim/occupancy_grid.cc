#include "clients/sim/occupancy_grid.h"

#include <Eigen/Geometry>
#include <cmath>

namespace sightline::sim {

OccupancyGrid::OccupancyGrid(const v1::OccupancyMap& map, double clearance)
    : width_(map.width()),
      height_(map.height()),
      resolution_(map.resolution()),
      clearance_(clearance),
      origin_(map.origin().position().x(), map.origin().position().y()),
      origin_yaw_(0.0),
      cells_(map.cells().begin(), map.cells().end()) {
  const auto& q = map.origin().orientation();
  if (q.w() != 0 || q.z() != 0) origin_yaw_ = 2.0 * std::atan2(q.z(), q.w());
  cells_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), kUnknown);
  standable_.assign(cells_.size(), 0);
  for (std::size_t i = 0; i < cells_.size(); ++i) standable_[i] = cells_[i] <= kMaxFree ? 1 : 0;
  // Stamp a disc of "too close" around every occupied cell: few occupied
  // cells in a room map, so this is cheaper than a distance transform.
  const int reach = static_cast<int>(std::ceil(clearance_ / resolution_));
  std::vector<Cell> disc;
  for (int dr = -reach; dr <= reach; ++dr)
    for (int dc = -reach; dc <= reach; ++dc)
      if (std::hypot(dc, dr) * resolution_ < clearance_) disc.push_back({dc, dr});
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    if (!Occupied(CellOf(i))) continue;
    const Cell c = CellOf(i);
    for (const Cell& d : disc) {
      const Cell n{c.col + d.col, c.row + d.row};
      if (Inside(n)) standable_[Index(n)] = 0;
    }
  }
}

std::optional<Cell> OccupancyGrid::CellAt(const Eigen::Vector2d& p_world) const {
  const Eigen::Vector2d local = Eigen::Rotation2Dd(-origin_yaw_) * (p_world - origin_);
  const double col = std::floor(local.x() / resolution_);
  const double row = std::floor(local.y() / resolution_);
  if (!(col >= 0.0 && col < width_ && row >= 0.0 && row < height_)) return std::nullopt;
  return Cell{static_cast<int>(col), static_cast<int>(row)};
}

Eigen::Vector2d OccupancyGrid::Centre(const Cell& cell) const {
  const Eigen::Vector2d local((cell.col + 0.5) * resolution_, (cell.row + 0.5) * resolution_);
  return origin_ + Eigen::Rotation2Dd(origin_yaw_) * local;
}

bool OccupancyGrid::Occupied(const Cell& cell) const {
  const std::uint8_t v = Value(cell);
  return v != kUnknown && v > kMaxFree;
}

bool OccupancyGrid::Standable(const Eigen::Vector2d& p_world) const {
  const auto cell = CellAt(p_world);
  return cell && Standable(*cell);
}

}  // namespace sightline::sim
