// Base motion: paths through standable cells only, and the time model.
#include "clients/sim/robot.h"

#include <gtest/gtest.h>

#include "tests/sim/test_env.h"

namespace sightline::sim {
namespace {

// 5 x 5 m, 0.1 m cells, a wall at x in [2.5, 2.6) from y = 0 to 4 m: the way
// from west to east goes around its north end at y = 4..5 m.
OccupancyGrid WallGrid(double clearance = 0.3) {
  return OccupancyGrid(
      testing::MakeMap(50, 50, 0.1, [](int col, int row) { return col == 25 && row < 40; }),
      clearance);
}

TEST(OccupancyGridTest, ClearanceKeepsTheBaseAwayFromOccupiedCells) {
  const OccupancyGrid grid = WallGrid();
  EXPECT_FALSE(grid.Standable(Eigen::Vector2d(2.55, 1.0)));  // on the wall
  EXPECT_FALSE(grid.Standable(Eigen::Vector2d(2.35, 1.0)));  // 0.2 m from it
  EXPECT_TRUE(grid.Standable(Eigen::Vector2d(2.15, 1.0)));   // 0.4 m
  EXPECT_FALSE(grid.Standable(Eigen::Vector2d(-1.0, 1.0)));  // off the map
}

TEST(PathTest, GoesAroundAnObstacle) {
  const OccupancyGrid grid = WallGrid();
  const Eigen::Vector2d from(1.0, 1.0), to(4.0, 1.0);
  const auto path = PlanPath(grid, from, to);
  ASSERT_TRUE(path.has_value());
  EXPECT_TRUE(path->points.front().isApprox(from));
  EXPECT_TRUE(path->points.back().isApprox(to));
  // Around the wall's end (the last wall cell's centre (2.55, 3.95), kept
  // 0.3 m away): the shortest way is twice the tangent from (1, 1) to that
  // disc, 2·3.32 m, plus the arc turning 134° on it, 0.7 m: 7.34 m, far more
  // than the 3 m straight line; grid paths are a little longer.
  EXPECT_GT(path->length, 7.3);
  EXPECT_LT(path->length, 7.8);
  double highest = 0;
  for (const auto& p : path->points) highest = std::max(highest, p.y());
  EXPECT_GT(highest, 4.2);
  // Every straight piece stays on standable cells.
  for (std::size_t i = 1; i < path->points.size(); ++i)
    for (double t = 0; t <= 1.0; t += 0.01)
      EXPECT_TRUE(grid.Standable(
          Eigen::Vector2d(path->points[i - 1] + t * (path->points[i] - path->points[i - 1]))))
          << "segment " << i << " at " << t;
}

TEST(PathTest, StraightWhenNothingIsInTheWay) {
  const OccupancyGrid grid = WallGrid();
  const auto path = PlanPath(grid, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(1.5, 3.5));
  ASSERT_TRUE(path.has_value());
  EXPECT_NEAR(path->length, std::hypot(1.0, 3.0), 0.05);
}

TEST(PathTest, UnreachableTargetHasNoPath) {
  // A wall across the whole map.
  const OccupancyGrid closed(testing::MakeMap(50, 50, 0.1, [](int col, int) { return col == 25; }),
                             0.3);
  EXPECT_FALSE(PlanPath(closed, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(4.0, 1.0)).has_value());
  // A goal too close to the wall, or off the map.
  EXPECT_FALSE(PlanPath(closed, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(2.4, 1.0)).has_value());
  EXPECT_FALSE(PlanPath(closed, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(9.0, 1.0)).has_value());
  const std::vector<double> distances = PathDistances(closed, Eigen::Vector2d(1.0, 1.0));
  EXPECT_TRUE(std::isinf(distances[closed.Index(*closed.CellAt(Eigen::Vector2d(4.0, 1.0)))]));
  EXPECT_NEAR(distances[closed.Index(*closed.CellAt(Eigen::Vector2d(1.0, 2.0)))], 1.0, 1e-9);
}

TEST(MoveTest, TimeAddsTravelTurnPanTiltAndRecognition) {
  const OccupancyGrid grid = WallGrid();
  v1::RobotState from, to;
  from.set_x(0.5);
  from.set_y(0.5);
  from.set_yaw_deg(170);
  to.set_x(0.5);
  to.set_y(2.0);
  to.set_yaw_deg(-100);  // 90° the short way round
  to.set_pan_deg(10);
  to.set_tilt_deg(-30);
  const Move move = PlanMove(grid, MotionModel{}, from, to, 2);
  ASSERT_TRUE(move.reachable);
  EXPECT_NEAR(move.path.length, 1.5, 1e-9);
  EXPECT_NEAR(move.base_rotation_deg, 90, 1e-9);
  EXPECT_NEAR(move.pan_tilt_deg, 30, 1e-9);
  // Detection: the recognizers' 2 s to settle, then 3 s per searched type.
  EXPECT_NEAR(move.time.travel, 1.5 / 0.3, 1e-9);
  EXPECT_NEAR(move.time.turn, 90.0 / 45, 1e-9);
  EXPECT_NEAR(move.time.pan_tilt, 30.0 / 60, 1e-9);
  EXPECT_NEAR(move.time.detection, 2 + 2 * 3.0, 1e-9);
  EXPECT_NEAR(move.seconds, 1.5 / 0.3 + 90.0 / 45 + 30.0 / 60 + 2 + 2 * 3.0, 1e-9);
}

}  // namespace
}  // namespace sightline::sim
