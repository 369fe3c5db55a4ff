// The simulated perception rule of search.md §6.
#include "clients/sim/perception.h"

#include <gtest/gtest.h>

#include "tests/sim/test_env.h"

namespace sightline::sim {
namespace {

// A camera at the origin looking along +x (its frame = the world frame).
const Eigen::Isometry3d kCamera = Eigen::Isometry3d::Identity();

WorldObject At(const std::string& type, const Eigen::Vector3d& p, double yaw_deg = 0) {
  WorldObject object;
  object.type = type;
  object.id = "1";
  object.T_world_object.translation() = p;
  object.T_world_object.linear() =
      Eigen::AngleAxisd(Radians(yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return object;
}

class PerceptionTest : public ::testing::Test {
 protected:
  Environment env = testing::MakeEnvironment();
};

TEST_F(PerceptionTest, BoxFullyInsideTheFrustumIsSeen) {
  Perception perception(env);
  // The cube's normal -x faces the camera when yaw = 0.
  EXPECT_TRUE(perception.Visible(kCamera, At("Cube", {1.0, 0.0, 0.04})));
}

TEST_F(PerceptionTest, BoxPartlyOutsideTheFrustumIsNotSeen) {
  Perception perception(env);
  // At x = 1 m the half-width of the view is tan(15°) ≈ 0.268 m for each lens
  // (lenses at y = -0.067 and 0.086): a centre at y = 0.33 leaves the near
  // corners outside the left lens (0.33 - 0.086 + 0.05 > 0.95·0.268) and
  // entirely outside the right one.
  EXPECT_FALSE(perception.Visible(kCamera, At("Cube", {1.0, 0.33, 0.04})));
  // Its centre alone would be inside the left lens's frustum.
  EXPECT_TRUE(perception.Visible(kCamera, At("Dot", {1.0, 0.33, 0.04})));
  // Too near and too far.
  EXPECT_FALSE(perception.Visible(kCamera, At("Cube", {0.42, 0.0, 0.04})));
  EXPECT_FALSE(perception.Visible(kCamera, At("Cube", {1.48, 0.0, 0.04})));
  EXPECT_TRUE(perception.Visible(kCamera, At("Cube", {1.40, 0.0, 0.04})));
}

TEST_F(PerceptionTest, NormalMustFaceTheLens) {
  Perception perception(env);
  // Turned by 180°: the normal points away from the camera.
  EXPECT_FALSE(perception.Visible(kCamera, At("Cube", {1.0, 0.0, 0.04}, 180)));
  // Turned by 60° the normal is 56° from the right lens (0.5 + 0.5 cos 112°
  // = 0.31 > 0.2); turned by 70° it is at least 66° from both (< 0.17).
  EXPECT_TRUE(perception.Visible(kCamera, At("Cube", {1.0, 0.0, 0.04}, 60)));
  EXPECT_FALSE(perception.Visible(kCamera, At("Cube", {1.0, 0.0, 0.04}, 70)));
}

TEST_F(PerceptionTest, OnlySearchedTypesAreDetected) {
  Perception perception(env);
  const std::vector<WorldObject> objects = {At("Cube", {1.0, 0.0, 0.04}),
                                            At("Dot", {1.0, 0.1, 0.0})};
  const auto detections = perception.Detect(kCamera, {"Dot"}, objects);
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].object->type, "Dot");
  EXPECT_TRUE(detections[0].T_world_object_reported.isApprox(objects[1].T_world_object));
}

TEST_F(PerceptionTest, NoiseAndMissesAreSeededAndOptional) {
  PerceptionOptions options;
  options.sigma_position = 0.01;
  options.seed = 7;
  const std::vector<WorldObject> objects = {At("Dot", {1.0, 0.0, 0.0})};
  Perception a(env, options), b(env, options);
  const auto da = a.Detect(kCamera, {"Dot"}, objects);
  const auto db = b.Detect(kCamera, {"Dot"}, objects);
  ASSERT_EQ(da.size(), 1u);
  ASSERT_EQ(db.size(), 1u);
  EXPECT_TRUE(da[0].T_world_object_reported.isApprox(db[0].T_world_object_reported));
  EXPECT_FALSE(da[0].T_world_object_reported.translation().isApprox(
      objects[0].T_world_object.translation(), 1e-9));
  options.miss_probability = 1.0;
  Perception blind(env, options);
  EXPECT_TRUE(blind.Detect(kCamera, {"Dot"}, objects).empty());
}

TEST_F(PerceptionTest, FurnitureOccludesOnlyWhenAskedTo) {
  // A camera south of the wall box looking north at an object behind it.
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
  camera.translation() = Eigen::Vector3d(1.5, 1.3, 1.0);
  camera.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const WorldObject behind = At("Dot", {1.5, 2.4, 1.0});
  EXPECT_TRUE(Perception(env).Visible(camera, behind));
  PerceptionOptions options;
  options.occlusion = true;
  EXPECT_FALSE(Perception(env, options).Visible(camera, behind));
  // In front of the wall it is still seen.
  EXPECT_TRUE(Perception(env, options).Visible(camera, At("Dot", {1.5, 1.95, 1.0})));
}

}  // namespace
}  // namespace sightline::sim
