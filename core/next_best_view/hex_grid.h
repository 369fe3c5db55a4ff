#pragma once
// Candidate positions on a hexagonal grid around the current best position,
// shrinking with a contractor (search.md §3.1).

#include <Eigen/Core>
#include <vector>

namespace sightline::core::nbv_internal {

struct HexGridSpec {
  double radius = 0.15;                 // hexagon radius at contractor 1, metres
  Eigen::Vector2d extent = {1.0, 1.0};  // the map's width and height, metres
};

// The grid's half-size in hexagon rows/columns at `contractor` (0, 1].
int HexGridSpan(const HexGridSpec& spec, double contractor);

// `centre` first, then the 2 * (2 span) * (2 span + 1) grid points: the
// corners of hexagons of radius r = contractor^0.382 * radius, so every
// point's nearest neighbours are r away. Unfiltered: the caller keeps the
// usable ones.
std::vector<Eigen::Vector2d> HexGrid(const Eigen::Vector2d& centre, double contractor,
                                     const HexGridSpec& spec);

}  // namespace sightline::core::nbv_internal
