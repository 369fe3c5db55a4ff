#pragma once
// Camera viewing directions on the golden-angle spiral of the unit sphere
// (search.md §3.2), filtered to those the pan/tilt head can reach.

#include <Eigen/Core>
#include <vector>

namespace sightline::core::nbv_internal {

// The original's N spiral samples as viewing axes: sample k of the spiral
// P_k = (rho cos(k*golden), rho sin(k*golden), z_k), z_k = 1 - (k + 1/2) 2/N,
// becomes the axis (P_x, P_y, -P_z), which is what the original's
// orientation Rz(atan2(P_y, P_x)) * Ry(asin(P_z)) looks along. The axes are
// unit vectors, sorted by increasing z.
std::vector<Eigen::Vector3d> GoldenSphereAxes(int count);

// The axes whose elevation asin(z) is within [tilt_min, tilt_max] (radians),
// in the input order.
std::vector<Eigen::Vector3d> ReachableAxes(const std::vector<Eigen::Vector3d>& axes,
                                           double tilt_min, double tilt_max);

}  // namespace sightline::core::nbv_internal
