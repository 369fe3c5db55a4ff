#pragma once
// A ROS map_server style occupancy grid with the distance of every cell from
// the nearest obstacle, so "may the base stand here?" is one lookup.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace sightline::core {

class OccupancyMap {
 public:
  // cells: row-major, width * height, 0..100 occupancy, 255 unknown. Cell
  // (col, row) covers origin + resolution * [col, col+1) x [row, row+1) in
  // the world frame rotated by origin_yaw about the origin. The caller
  // validates sizes (a mismatch is a programming error).
  OccupancyMap(int width, int height, double resolution, Eigen::Vector2d origin, double origin_yaw,
               std::vector<std::uint8_t> cells);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  // Metric extent (width and height in metres).
  Eigen::Vector2d Extent() const;

  // True if p lies on a known cell with occupancy <= kMaxStandableOccupancy
  // whose centre is at least `clearance` metres from every cell with
  // occupancy above it. Outside the map: false.
  bool Standable(const Eigen::Vector2d& p_world, double clearance) const;

  // Metres from the centre of p's cell to the centre of the nearest cell
  // with occupancy above kMaxStandableOccupancy (unknown cells are not
  // obstacles); infinity if the map has none, -1 outside the map.
  double ObstacleDistance(const Eigen::Vector2d& p_world) const;

  // Cell (col, row), 0 <= col < width, 0 <= row < height: its centre in the
  // world, and whether it is a known cell above kMaxStandableOccupancy.
  Eigen::Vector2d CellCentre(int col, int row) const;
  bool Occupied(int col, int row) const;
  bool Unknown(int col, int row) const;

  static constexpr std::uint8_t kUnknown = 255;
  static constexpr std::uint8_t kMaxStandableOccupancy = 40;

 private:
  int width_;
  int height_;
  double resolution_;
  Eigen::Vector2d origin_;
  double origin_yaw_;
  std::vector<std::uint8_t> cells_;
  std::vector<float> obstacle_distance_;  // metres, per cell

  // The cell index of p, or -1 outside the map.
  long long CellIndex(const Eigen::Vector2d& p_world) const;
};

}  // namespace sightline::core
