#include "core/next_best_view/sphere_samples.h"

#include <algorithm>
#include <cmath>

namespace sightline::core::nbv_internal {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

std::vector<Eigen::Vector3d> GoldenSphereAxes(int count) {
  std::vector<Eigen::Vector3d> axes;
  if (count <= 0) return axes;
  axes.reserve(static_cast<std::size_t>(count));
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  const double dz = 2.0 / count;
  for (int k = 0; k < count; ++k) {
    const double z = 1.0 - dz / 2.0 - k * dz;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double lambda = k * golden_angle;
    axes.emplace_back(rho * std::cos(lambda), rho * std::sin(lambda), -z);
  }
  return axes;
}

std::vector<Eigen::Vector3d> ReachableAxes(const std::vector<Eigen::Vector3d>& axes,
                                           double tilt_min, double tilt_max) {
  std::vector<Eigen::Vector3d> reachable;
  for (const Eigen::Vector3d& axis : axes) {
    const double elevation = std::asin(std::clamp(axis.z(), -1.0, 1.0));
    if (elevation >= tilt_min && elevation <= tilt_max) reachable.push_back(axis);
  }
  return reachable;
}

}  // namespace sightline::core::nbv_internal
