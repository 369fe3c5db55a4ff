#pragma once
// The occupancy map as the robot's base sees it: which cells it may stand
// on. The rule is the server's (docs/api.md RobotModel.clearance): a known
// cell of occupancy <= 40 whose centre is at least `clearance` from the
// centre of every occupied (> 40) cell; unknown cells are not traversable
// but do not push the robot away either.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "sightline/v1/search.pb.h"

namespace sightline::sim {

struct Cell {
  int col = 0;
  int row = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

class OccupancyGrid {
 public:
  static constexpr std::uint8_t kUnknown = 255;
  static constexpr std::uint8_t kMaxFree = 40;

  // `map` as in the API (cells row-major from the lowest row).
  explicit OccupancyGrid(const v1::OccupancyMap& map, double clearance = 0.55);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  double clearance() const { return clearance_; }

  // The cell under a world point; nullopt outside the map.
  std::optional<Cell> CellAt(const Eigen::Vector2d& p_world) const;
  Eigen::Vector2d Centre(const Cell& cell) const;
  std::uint8_t Value(const Cell& cell) const { return cells_[Index(cell)]; }
  bool Occupied(const Cell& cell) const;
  bool Standable(const Cell& cell) const { return standable_[Index(cell)] != 0; }
  bool Standable(const Eigen::Vector2d& p_world) const;
  bool Inside(const Cell& cell) const {
    return cell.col >= 0 && cell.row >= 0 && cell.col < width_ && cell.row < height_;
  }
  std::size_t Index(const Cell& cell) const {
    return static_cast<std::size_t>(cell.row) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(cell.col);
  }
  Cell CellOf(std::size_t index) const {
    return {static_cast<int>(index % static_cast<std::size_t>(width_)),
            static_cast<int>(index / static_cast<std::size_t>(width_))};
  }

 private:
  int width_;
  int height_;
  double resolution_;
  double clearance_;
  Eigen::Vector2d origin_;
  double origin_yaw_;
  std::vector<std::uint8_t> cells_;
  std::vector<std::uint8_t> standable_;
};

}  // namespace sightline::sim
