// The SVG picture has every element the issue asks for.
#include "clients/sim/picture.h"

#include <gtest/gtest.h>

#include "tests/sim/test_env.h"

namespace sightline::sim {
namespace {

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(PictureTest, ShowsMapFurnitureViewsObjectsAndPredictions) {
  World world;
  world.env = testing::MakeEnvironment();
  WorldObject seen{"Dot", "1", Eigen::Isometry3d::Identity()};
  seen.T_world_object.translation() = Eigen::Vector3d(2.0, 1.0, 1.45);
  WorldObject hidden{"Dot", "2", Eigen::Isometry3d::Identity()};
  hidden.T_world_object.translation() = Eigen::Vector3d(0.5, 3.5, 1.45);
  world.objects = {seen, hidden};
  v1::RobotState start;
  start.set_x(1.0);
  start.set_y(1.0);
  Episode episode(world, {}, MotionModel{}, start);
  // Facing +x from (1, 1) with the head level: the Dot 1 m ahead is seen.
  v1::RobotState look = start;
  look.set_tilt_deg(0);
  const ViewRecord& record = episode.TakeView(look, {"Dot"}, "coverage");
  ASSERT_EQ(record.detections.size(), 1u);
  v1::PredictedPose prediction;
  prediction.mutable_pose()->mutable_position()->set_x(0.6);
  prediction.mutable_pose()->mutable_position()->set_y(3.4);
  prediction.mutable_pose()->mutable_orientation()->set_w(1);

  PictureOptions options;
  options.title = "a <test> run";
  const std::string svg = RenderPicture(episode, {prediction}, options);
  EXPECT_TRUE(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_TRUE(svg.ends_with("</svg>\n"));
  EXPECT_GT(Count(svg, "fill=\"#333333\""), 0u);       // occupied map cells
  EXPECT_EQ(Count(svg, "<title>Wall_1</title>"), 1u);  // the furniture box
  EXPECT_EQ(Count(svg, "<title>view 1 (coverage), 1 detections</title>"), 1u);
  EXPECT_EQ(Count(svg, "<title>Dot 1 (found)</title>"), 1u);
  EXPECT_EQ(Count(svg, "<title>Dot 2 (missing)</title>"), 1u);
  EXPECT_EQ(Count(svg, "fill=\"#1a9641\" stroke"), 1u);  // found: green
  EXPECT_EQ(Count(svg, "fill=\"#d7191c\" stroke"), 1u);  // missing: red
  EXPECT_EQ(Count(svg, "r=\"1.5\""), 1u);                // the predicted pose
  EXPECT_EQ(Count(svg, "a &lt;test&gt; run"), 1u);       // escaped title
}

}  // namespace
}  // namespace sightline::sim
