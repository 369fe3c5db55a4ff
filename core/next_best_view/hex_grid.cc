#include "core/next_best_view/hex_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace sightline::core::nbv_internal {
namespace {

constexpr double kPi = 3.14159265358979323846;

double HexRadius(const HexGridSpec& spec, double contractor) {
  return std::pow(contractor, 0.382) * spec.radius;
}

}  // namespace

int HexGridSpan(const HexGridSpec& spec, double contractor) {
  const double r = HexRadius(spec, contractor);
  const double h = r * std::cos(kPi / 6.0);
  const int span_x = static_cast<int>(std::ceil(contractor * 0.5 * spec.extent.x() / h));
  const int span_y = static_cast<int>(std::ceil(contractor * 0.25 * spec.extent.y() / r));
  return std::max(std::max(span_x, span_y), 0);
}

std::vector<Eigen::Vector2d> HexGrid(const Eigen::Vector2d& centre, double contractor,
                                     const HexGridSpec& spec) {
  const double r = HexRadius(spec, contractor);
  const double h = r * std::cos(kPi / 6.0);
  const int span = HexGridSpan(spec, contractor);
  std::vector<Eigen::Vector2d> points;
  points.reserve(1 + 2 * static_cast<std::size_t>(2 * span) * (2 * span + 1));
  points.push_back(centre);
  for (int ix = -span; ix < span; ++ix) {
    for (int iy = -span; iy <= span; ++iy) {
      const double offset = (std::abs(iy) % 2 == 0) ? h : 0.0;
      const double x = centre.x() + 2.0 * h * ix + offset;
      points.emplace_back(x, centre.y() + 0.5 * r + 1.5 * r * iy);
      points.emplace_back(x, centre.y() - 0.5 * r + 1.5 * r * iy);
    }
  }
  return points;
}

}  // namespace sightline::core::nbv_internal
