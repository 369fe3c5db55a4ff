// World files: the objects are checked against the environment and every
// error names the entry (index and type).
#include "clients/sim/world.h"

#include <gtest/gtest.h>

#include "tests/sim/test_env.h"
#include "tests/support/real_data.h"

namespace sightline::sim {
namespace {

std::string Objects(const std::string& entries) { return "{\"objects\": [" + entries + "]}"; }

const std::string kGoodCube =
    R"({"type": "Cube", "id": "a", "position": [1, 1, 0.75], "orientation": [1, 0, 0, 0]})";

// The message of the WorldError thrown for `text`, or "" if none.
std::string ErrorOf(const std::string& text, const Environment& env) {
  try {
    ParseWorldObjects(text, env);
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

TEST(WorldTest, ReadsObjectsWithNormalizedOrientation) {
  const Environment env = testing::MakeEnvironment();
  const auto objects = ParseWorldObjects(
      Objects(
          kGoodCube +
          R"(, {"type": "Dot", "id": "b", "position": [2, 1, 0.5], "orientation": [0, 0, 0, 2]})"),
      env);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].type, "Cube");
  EXPECT_EQ(objects[0].id, "a");
  EXPECT_TRUE(objects[0].T_world_object.translation().isApprox(Eigen::Vector3d(1, 1, 0.75)));
  // (0, 0, 0, 2) is a half turn about z once normalized.
  EXPECT_TRUE(objects[1].T_world_object.linear().isApprox(
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix()));
}

TEST(WorldTest, UnknownTypeNamesTheEntry) {
  const Environment env = testing::MakeEnvironment();
  const std::string error = ErrorOf(
      Objects(
          kGoodCube +
          R"(, {"type": "Teapot", "id": "t", "position": [1, 1, 1], "orientation": [1, 0, 0, 0]})"),
      env);
  EXPECT_EQ(error, "objects[1] (Teapot): unknown type (not in the object database)");
}

TEST(WorldTest, BadPosesNameTheEntry) {
  const Environment env = testing::MakeEnvironment();
  // JSON has no NaN; a string in its place is how one reaches a file.
  EXPECT_EQ(
      ErrorOf(
          Objects(R"({"type": "Cube", "position": [1, "NaN", 1], "orientation": [1, 0, 0, 0]})"),
          env),
      "objects[0] (Cube): bad pose: position must be 3 finite numbers");
  EXPECT_EQ(
      ErrorOf(Objects(kGoodCube +
                      R"(, {"type": "Dot", "position": [1, 1, 1], "orientation": [0, 0, 0, 0]})"),
              env),
      "objects[1] (Dot): bad pose: zero quaternion");
  EXPECT_EQ(
      ErrorOf(Objects(R"({"type": "Dot", "position": [1, 1, 1], "orientation": [1, 0, 0]})"), env),
      "objects[0] (Dot): bad pose: orientation must be 4 finite numbers (w, x, y, z)");
}

TEST(WorldTest, ObjectInsideAWallNamesTheEntryAndTheWall) {
  Environment env = testing::MakeEnvironment();
  const std::string in_wall =
      R"({"type": "Cube", "id": "w", "position": [1.5, 2.05, 1.0], "orientation": [1, 0, 0, 0]})";
  EXPECT_EQ(ErrorOf(Objects(kGoodCube + "," + in_wall), env),
            "objects[1] (Cube): inside a wall (Wall_1)");
  // Without the box, the occupied map cell under a low object tells.
  env.furniture.clear();
  const std::string low =
      R"({"type": "Dot", "position": [0.5, 2.05, 0.1], "orientation": [1, 0, 0, 0]})";
  EXPECT_EQ(ErrorOf(Objects(low), env),
            "objects[0] (Dot): inside a wall (occupied map cell, below 0.3 m)");
  // Higher up over an occupied cell is an object on furniture: fine.
  const std::string on_table =
      R"({"type": "Dot", "position": [0.5, 2.05, 0.75], "orientation": [1, 0, 0, 0]})";
  EXPECT_EQ(ErrorOf(Objects(on_table), env), "");
}

TEST(WorldTest, WallBoxOverFreeMapCellsIsNotAWall) {
  // The lab's furniture boxes are rough: a marker hangs inside one where the
  // map shows no wall. Only both together make an object "inside a wall".
  Environment env = testing::MakeEnvironment();
  Box rough;
  rough.name = "Wall_2";
  rough.centre = Eigen::Vector3d(3.5, 1.0, 1.0);
  rough.size = Eigen::Vector3d(0.15, 1.0, 2.0);
  env.furniture.push_back(rough);
  const std::string marker =
      R"({"type": "Dot", "position": [3.5, 1.0, 1.5], "orientation": [1, 0, 0, 0]})";
  EXPECT_EQ(ErrorOf(Objects(marker), env), "");
}

TEST(WorldTest, DuplicateAndMissingTypeNameTheEntry) {
  const Environment env = testing::MakeEnvironment();
  EXPECT_EQ(ErrorOf(Objects(kGoodCube + "," + kGoodCube), env),
            "objects[1] (Cube): same type and id as objects[0]");
  EXPECT_EQ(ErrorOf(Objects(R"({"position": [1, 1, 1]})"), env), "objects[0]: missing type");
  EXPECT_EQ(ErrorOf("{\"things\": []}", env), "objects: expected an array of objects");
}

// Every world shipped with the real data loads with its environment.
TEST(WorldTest, RealWorldsLoad) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  int worlds = 0;
  for (const auto& entry : std::filesystem::directory_iterator(data / "worlds")) {
    if (entry.path().extension() != ".json") continue;
    ++worlds;
    try {
      const World world = LoadWorld(entry.path());
      EXPECT_FALSE(world.objects.empty()) << entry.path();
      EXPECT_FALSE(world.env.start_poses.empty());
    } catch (const WorldError& e) {
      ADD_FAILURE() << e.what();
    }
  }
  EXPECT_GE(worlds, 5);
}

}  // namespace
}  // namespace sightline::sim
