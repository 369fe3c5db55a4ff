#pragma once
// Points hashed into cubic cells, so "which of them lie within r of here"
// costs what the points near there cost, not what all of them do: a query
// of thousands of objects of one type (a detector that reports no ids)
// would otherwise compare every hypothesis with every object.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace sightline::core {

class PointGrid {
 public:
  // `cell` in the points' unit; a query radius near it visits 27 cells.
  PointGrid(std::vector<Eigen::Vector3d> points, double cell);

  // Indices of the points within `radius` of `centre`, ascending, into `out`.
  void Within(const Eigen::Vector3d& centre, double radius, std::vector<int>& out) const;

 private:
  using Cell = std::array<int64_t, 3>;
  Cell CellOf(const Eigen::Vector3d& p) const;

  double inverse_cell_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::pair<Cell, int>> sorted_;  // (cell, index) ascending
};

}  // namespace sightline::core
