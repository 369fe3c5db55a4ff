#include "clients/sim/visibility.h"

#include <cmath>

#include "clients/sim/robot.h"

namespace sightline::sim {

std::vector<ObjectVisibility> CheckVisibility(const World& world, const Perception& perception,
                                              const v1::RobotState& start) {
  std::vector<ObjectVisibility> result;
  for (const WorldObject& object : world.objects) result.push_back({&object, 0, std::nullopt});
  const OccupancyGrid& grid = *world.env.grid;
  const std::vector<double> reachable = PathDistances(grid, Eigen::Vector2d(start.x(), start.y()));
  const int stride = std::max(1, static_cast<int>(std::round(0.1 / grid.resolution())));
  const double reach =
      world.env.camera.far + world.env.robot.base_to_pan_tilt.head<2>().norm() + 0.5;
  for (int row = 0; row < grid.height(); row += stride) {
    for (int col = 0; col < grid.width(); col += stride) {
      const Cell cell{col, row};
      if (!grid.Standable(cell) || !std::isfinite(reachable[grid.Index(cell)])) continue;
      const Eigen::Vector2d p = grid.Centre(cell);
      for (ObjectVisibility& v : result) {
        if ((v.object->T_world_object.translation().head<2>() - p).norm() > reach) continue;
        for (int heading = 0; heading < 360; heading += 10) {
          for (double tilt = world.env.robot.tilt_min_deg; tilt <= world.env.robot.tilt_max_deg;
               tilt += 5) {
            v1::RobotState state;
            state.set_x(p.x());
            state.set_y(p.y());
            state.set_yaw_deg(heading);
            state.set_tilt_deg(tilt);
            if (!perception.Visible(CameraPose(world.env.robot, state), *v.object)) continue;
            if (v.views++ == 0) v.example = state;
          }
        }
      }
    }
  }
  return result;
}

}  // namespace sightline::sim
