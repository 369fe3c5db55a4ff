#include "core/next_best_view/occupancy_map.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <utility>

namespace sightline::core {
namespace {

// Felzenszwalb & Huttenlocher's 1-D squared distance transform: out[q] =
// min_p (q - p)^2 + f[p], f being 0 at obstacles and infinity elsewhere (or
// the column pass's squared distances). Infinite entries never lie on the
// lower envelope and are skipped. v, z: scratch of size n and n + 1.
void SquaredDistance1D(std::vector<double>& f, std::vector<int>& v, std::vector<double>& z,
                       std::vector<double>& out) {
  const int n = static_cast<int>(f.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[static_cast<std::size_t>(q)] == kInf) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    double s;
    while (true) {
      const int p = v[static_cast<std::size_t>(k)];
      s = ((f[static_cast<std::size_t>(q)] + static_cast<double>(q) * q) -
           (f[static_cast<std::size_t>(p)] + static_cast<double>(p) * p)) /
          (2.0 * (q - p));
      if (s <= z[static_cast<std::size_t>(k)] && k > 0) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = s;
    z[static_cast<std::size_t>(k) + 1] = kInf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[static_cast<std::size_t>(q)] = kInf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(j) + 1] < q) ++j;
    const int p = v[static_cast<std::size_t>(j)];
    const double d = static_cast<double>(q - p);
    out[static_cast<std::size_t>(q)] = d * d + f[static_cast<std::size_t>(p)];
  }
}

}  // namespace

OccupancyMap::OccupancyMap(int width, int height, double resolution, Eigen::Vector2d origin,
                           double origin_yaw, std::vector<std::uint8_t> cells)
    : width_(width),
      height_(height),
      resolution_(resolution),
      origin_(std::move(origin)),
      origin_yaw_(origin_yaw),
      cells_(std::move(cells)) {
  const std::size_t w = static_cast<std::size_t>(width_);
  const std::size_t h = static_cast<std::size_t>(height_);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto obstacle = [&](std::size_t i) {
    return cells_[i] != kUnknown && cells_[i] > kMaxStandableOccupancy;
  };
  // Squared distances in cells: columns first, then rows.
  std::vector<double> squared(w * h);
  const std::size_t longest = std::max(w, h);
  std::vector<double> f(longest), out(longest), z(longest + 1);
  std::vector<int> v(longest);
  f.resize(h);
  out.resize(h);
  for (std::size_t col = 0; col < w; ++col) {
    for (std::size_t row = 0; row < h; ++row) f[row] = obstacle(row * w + col) ? 0.0 : kInf;
    SquaredDistance1D(f, v, z, out);
    for (std::size_t row = 0; row < h; ++row) squared[row * w + col] = out[row];
  }
  f.resize(w);
  out.resize(w);
  obstacle_distance_.resize(w * h);
  for (std::size_t row = 0; row < h; ++row) {
    for (std::size_t col = 0; col < w; ++col) f[col] = squared[row * w + col];
    SquaredDistance1D(f, v, z, out);
    for (std::size_t col = 0; col < w; ++col) {
      obstacle_distance_[row * w + col] =
          out[col] == kInf ? std::numeric_limits<float>::infinity()
                           : static_cast<float>(std::sqrt(out[col]) * resolution_);
    }
  }
}

Eigen::Vector2d OccupancyMap::Extent() const {
  return Eigen::Vector2d(width_ * resolution_, height_ * resolution_);
}

long long OccupancyMap::CellIndex(const Eigen::Vector2d& p_world) const {
  const Eigen::Vector2d local = Eigen::Rotation2Dd(-origin_yaw_) * (p_world - origin_);
  const double col = std::floor(local.x() / resolution_);
  const double row = std::floor(local.y() / resolution_);
  if (!(col >= 0.0 && col < width_ && row >= 0.0 && row < height_)) return -1;
  return static_cast<long long>(row) * width_ + static_cast<long long>(col);
}

double OccupancyMap::ObstacleDistance(const Eigen::Vector2d& p_world) const {
  const long long index = CellIndex(p_world);
  if (index < 0) return -1.0;
  return obstacle_distance_[static_cast<std::size_t>(index)];
}

Eigen::Vector2d OccupancyMap::CellCentre(int col, int row) const {
  return origin_ +
         Eigen::Rotation2Dd(origin_yaw_) * (Eigen::Vector2d(col + 0.5, row + 0.5) * resolution_);
}

bool OccupancyMap::Occupied(int col, int row) const {
  const std::uint8_t cell =
      cells_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
             static_cast<std::size_t>(col)];
  return cell != kUnknown && cell > kMaxStandableOccupancy;
}

bool OccupancyMap::Unknown(int col, int row) const {
  return cells_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                static_cast<std::size_t>(col)] == kUnknown;
}

bool OccupancyMap::Standable(const Eigen::Vector2d& p_world, double clearance) const {
  const long long index = CellIndex(p_world);
  if (index < 0) return false;
  const std::uint8_t cell = cells_[static_cast<std::size_t>(index)];
  if (cell == kUnknown || cell > kMaxStandableOccupancy) return false;
  return obstacle_distance_[static_cast<std::size_t>(index)] >= clearance;
}

}  // namespace sightline::core
