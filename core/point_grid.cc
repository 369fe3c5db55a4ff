#include "core/point_grid.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace sightline::core {
namespace {

// Cells beyond this from the origin are one: far beyond any room, and
// no cell index overflows.
constexpr double kLargestCell = 1e12;

}  // namespace

PointGrid::PointGrid(std::vector<Eigen::Vector3d> points, double cell)
    : inverse_cell_(1.0 / cell), points_(std::move(points)) {
  sorted_.reserve(points_.size());
  for (size_t i = 0; i < points_.size(); ++i)
    sorted_.emplace_back(CellOf(points_[i]), static_cast<int>(i));
  std::sort(sorted_.begin(), sorted_.end());
}

PointGrid::Cell PointGrid::CellOf(const Eigen::Vector3d& p) const {
  Cell cell;
  for (int axis = 0; axis < 3; ++axis) {
    const double at = std::floor(p[axis] * inverse_cell_);
    // NaN compares false both ways and lands in cell 0.
    cell[axis] = static_cast<int64_t>(at > kLargestCell    ? kLargestCell
                                      : at < -kLargestCell ? -kLargestCell
                                      : at == at           ? at
                                                           : 0.0);
  }
  return cell;
}

void PointGrid::Within(const Eigen::Vector3d& centre, double radius, std::vector<int>& out) const {
  out.clear();
  const Cell low = CellOf(centre - Eigen::Vector3d::Constant(radius));
  const Cell high = CellOf(centre + Eigen::Vector3d::Constant(radius));
  const double radius2 = radius * radius;
  // A radius of many cells is cheaper as one pass over the points.
  double columns = 1.0;
  for (int axis = 0; axis < 2; ++axis) columns *= static_cast<double>(high[axis] - low[axis] + 1);
  if (columns > static_cast<double>(points_.size())) {
    for (size_t i = 0; i < points_.size(); ++i) {
      if ((points_[i] - centre).squaredNorm() <= radius2) out.push_back(static_cast<int>(i));
    }
    return;
  }
  for (int64_t x = low[0]; x <= high[0]; ++x) {
    for (int64_t y = low[1]; y <= high[1]; ++y) {
      // The cells along z of one (x, y) are consecutive in the sorted order.
      auto it = std::lower_bound(sorted_.begin(), sorted_.end(),
                                 std::pair<Cell, int>{{x, y, low[2]}, -1});
      for (;
           it != sorted_.end() && it->first[0] == x && it->first[1] == y && it->first[2] <= high[2];
           ++it) {
        if ((points_[it->second] - centre).squaredNorm() <= radius2) out.push_back(it->second);
      }
    }
  }
  std::sort(out.begin(), out.end());
}

}  // namespace sightline::core
