#pragma once
// A small synthetic environment for the simulator's unit tests: a 4 x 4 m
// map (0.1 m cells) with a wall row along y = 2 m, one wall box, and two
// object types (a 10 cm cube facing -x, and a type without box or normals).

#include <memory>
#include <string>

#include "clients/sim/world.h"

namespace sightline::sim::testing {

// Map cells: free everywhere, occupied where `occupied(col, row)`.
template <typename Occupied>
v1::OccupancyMap MakeMap(int width, int height, double resolution, Occupied occupied) {
  v1::OccupancyMap map;
  map.set_width(width);
  map.set_height(height);
  map.set_resolution(resolution);
  map.mutable_origin()->mutable_orientation()->set_w(1);
  std::string cells(static_cast<std::size_t>(width * height), '\0');
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col)
      if (occupied(col, row)) cells[static_cast<std::size_t>(row * width + col)] = 100;
  map.set_cells(cells);
  return map;
}

inline Environment MakeEnvironment() {
  Environment env;
  // A wall along the row at y in [2.0, 2.1) from x = 0 to 3 m; free beyond.
  env.map = MakeMap(40, 40, 0.1, [](int col, int row) { return row == 20 && col < 30; });
  env.grid = std::make_shared<OccupancyGrid>(env.map, 0.3);
  Box wall;
  wall.name = "Wall_1";
  wall.centre = Eigen::Vector3d(1.5, 2.05, 1.0);
  wall.size = Eigen::Vector3d(3.0, 0.1, 2.0);
  env.furniture.push_back(wall);
  TypeModel cube;
  for (double x : {-0.05, 0.05})
    for (double y : {-0.05, 0.05})
      for (double z : {-0.05, 0.05}) cube.corners.emplace_back(x, y, z);
  cube.normals.emplace_back(-1, 0, 0);  // recognizable from -x only
  env.types["Cube"] = cube;
  env.types["Dot"] = TypeModel{};
  return env;
}

}  // namespace sightline::sim::testing
