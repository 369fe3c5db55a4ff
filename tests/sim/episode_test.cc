// The episode's bookkeeping and the coverage plan, without a server.
#include "clients/sim/episode.h"

#include <gtest/gtest.h>

#include <set>

#include "clients/sim/coverage_plan.h"
#include "tests/sim/test_env.h"

namespace sightline::sim {
namespace {

v1::RobotState State(double x, double y, double yaw = 0, double tilt = 0) {
  v1::RobotState s;
  s.set_x(x);
  s.set_y(y);
  s.set_yaw_deg(yaw);
  s.set_tilt_deg(tilt);
  return s;
}

World DotWorld() {
  World world;
  world.env = testing::MakeEnvironment();
  WorldObject dot{"Dot", "1", Eigen::Isometry3d::Identity()};
  dot.T_world_object.translation() = Eigen::Vector3d(2.0, 1.0, 1.45);
  world.objects = {dot};
  return world;
}

TEST(EpisodeTest, UnreachableViewIsCountedWithoutMovingOrDetecting) {
  const World world = DotWorld();
  Episode episode(world, {}, MotionModel{}, State(1.0, 1.0));
  // On the wall: no base may stand there.
  const ViewRecord& record = episode.TakeView(State(1.0, 2.05), {"Dot"}, "asr");
  EXPECT_FALSE(record.reachable);
  EXPECT_EQ(record.index, 1);
  EXPECT_TRUE(record.detections.empty());
  EXPECT_DOUBLE_EQ(record.travel, 0);
  EXPECT_DOUBLE_EQ(episode.robot().y(), 1.0);
  EXPECT_DOUBLE_EQ(record.target.y(), 2.05);
  EXPECT_EQ(episode.views().size(), 1u);
}

TEST(EpisodeTest, DetectionsAreFusedPerObjectAndTheViewMessageMatches) {
  const World world = DotWorld();
  Episode episode(world, {}, MotionModel{}, State(1.0, 1.0));
  const ViewRecord& first = episode.TakeView(State(1.0, 1.0), {"Dot"}, "coverage");
  EXPECT_EQ(first.new_objects, 1);
  const ViewRecord& second = episode.TakeView(State(1.1, 1.0), {"Dot"}, "coverage");
  EXPECT_EQ(second.detections.size(), 1u);
  EXPECT_EQ(second.new_objects, 0);
  EXPECT_EQ(episode.found().size(), 1u);
  EXPECT_NEAR(episode.travel(), 0.1, 1e-9);
  // Looking away: nothing.
  EXPECT_TRUE(episode.TakeView(State(1.1, 1.0, 180), {"Dot"}, "coverage").detections.empty());
  const v1::View view = Episode::ViewMessage(episode.views()[1]);
  EXPECT_TRUE(
      ToIsometry(view.camera_pose()).isApprox(CameraPose(world.env.robot, State(1.1, 1.0)), 1e-9));
  ASSERT_EQ(view.object_types_size(), 1);
  EXPECT_EQ(view.object_types(0), "Dot");
}

TEST(CoveragePlanTest, EveryReachablePositionWithEightHeadingsTimesTheTiltsNearestFirst) {
  const World world = DotWorld();
  const OccupancyGrid& grid = *world.env.grid;
  v1::RobotState robot = State(0.5, 0.5);
  CoveragePlan plan(grid, robot, {.tilts_deg = {-45, -5}});
  ASSERT_GT(plan.positions(), 0u);
  EXPECT_EQ(plan.remaining(), plan.positions() * 16);
  std::set<std::pair<double, double>> positions;
  std::size_t views = 0;
  double last_x = robot.x(), last_y = robot.y();
  int changes = 0;
  std::vector<double> tilts;
  std::set<double> headings_here;
  while (const auto view = plan.Next(robot)) {
    ++views;
    EXPECT_TRUE(grid.Standable(Eigen::Vector2d(view->x(), view->y())));
    if (view->x() != last_x || view->y() != last_y) {
      ++changes;
      headings_here.clear();
    }
    headings_here.insert(view->yaw_deg());
    EXPECT_LE(headings_here.size(), 8u);
    tilts.push_back(view->tilt_deg());
    last_x = view->x();
    last_y = view->y();
    positions.insert({view->x(), view->y()});
    robot = *view;
  }
  EXPECT_EQ(views, plan.positions() * 16);
  EXPECT_EQ(positions.size(), plan.positions());
  // All headings and tilts of a position are taken before moving on, every
  // tilt at one heading before turning.
  EXPECT_EQ(static_cast<std::size_t>(changes), plan.positions());
  for (std::size_t i = 0; i < tilts.size(); ++i) EXPECT_EQ(tilts[i], i % 2 == 0 ? -45 : -5) << i;
  EXPECT_EQ(plan.remaining(), 0u);
  EXPECT_THROW(CoveragePlan(grid, robot, {.tilts_deg = {}}), std::invalid_argument);
}

}  // namespace
}  // namespace sightline::sim
