// The committed example data is what the generator writes, and it reads
// back as the demonstrations, queries and world examples/README.md describes.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "formats/demonstration_file.h"
#include "formats/occupancy_map_file.h"
#include "tests/support/build_paths.h"

namespace sightline {
namespace {

using testing::ExamplesDir;
using testing::MakeExamplesProgram;

namespace fs = std::filesystem;

const fs::path kExamplesDir = ExamplesDir();

const char* const kQueryFiles[] = {
    "breakfast_complete.json", "breakfast_partial.json",   "breakfast_cluttered.json",
    "breakfast_rotated.json",  "breakfast_scrambled.json", "coffee_and_breakfast.json",
};

// The environment of the example world, under the names sightline-sim reads.
const char* const kEnvFiles[] = {
    "lab_map.json",         "lab_furniture_boxes.json", "object_bounding_boxes.json",
    "object_database.json", "robot_camera_params.json",
};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "sightline-examples-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(ExampleData, GeneratorReproducesCommittedFilesByteForByte) {
  TempDir out;
  const std::string command =
      "'" + MakeExamplesProgram() + "' --seed 1 --out '" + out.path().string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  std::set<fs::path> written;
  for (const auto& entry : fs::recursive_directory_iterator(out.path())) {
    if (entry.is_regular_file()) written.insert(fs::relative(entry.path(), out.path()));
  }
  std::set<fs::path> expected = {"breakfast.json", "worlds/breakfast_kitchen.json",
                                 "http/upload_breakfast_setting.json",
                                 "http/recognize_breakfast_partial.json"};
  for (const char* name : kQueryFiles) expected.insert(fs::path("queries") / name);
  for (const char* name : kEnvFiles) expected.insert(fs::path("env") / name);
  EXPECT_EQ(written, expected);

  for (const fs::path& file : expected) {
    // Not EXPECT_EQ on the texts: a 90 kB diff helps nobody; say which file.
    EXPECT_TRUE(ReadFile(out.path() / file) == ReadFile(kExamplesDir / file))
        << file << " differs from the generator's output; regenerate (examples/README.md)";
  }
}

TEST(ExampleData, DemonstrationsHaveTheDocumentedCategoriesAndObjects) {
  const auto scenes = formats::ParseDemonstrationJson(ReadFile(kExamplesDir / "breakfast.json"));
  ASSERT_EQ(scenes.size(), 2u);

  const std::map<std::string, std::set<std::string>> expected_objects = {
      {"breakfast_setting", {"Placemat#1", "Plate#1", "Cup#1", "Knife#1", "Fork#1", "Spoon#1"}},
      {"coffee_corner", {"CoffeeMachine#1", "Cup#2", "SugarBowl#1", "MilkJug#1"}},
  };
  const std::set<std::string> symmetric = {"Plate", "Cup", "SugarBowl"};
  for (const auto& scene : scenes) {
    const std::string& category = scene.header.category();
    ASSERT_TRUE(expected_objects.contains(category)) << category;
    EXPECT_EQ(scene.header.source(), "sightline-make-examples seed 1");
    EXPECT_EQ(scene.snapshots.size(), 60u) << category;

    const int scene_size = static_cast<int>(expected_objects.at(category).size());
    std::set<std::string> seen;
    std::size_t observations = 0;
    for (const auto& snapshot : scene.snapshots) {
      // Occasionally one object is missing, never most of them.
      EXPECT_GE(snapshot.objects_size(), scene_size - 2) << category;
      for (const auto& object : snapshot.objects()) {
        seen.insert(object.type() + "#" + object.id());
        ++observations;
      }
    }
    EXPECT_EQ(seen, expected_objects.at(category));
    const std::size_t possible = scene.snapshots.size() * expected_objects.at(category).size();
    // About 3 % missing: some, but few.
    EXPECT_LT(observations, possible) << category;
    EXPECT_GT(observations, possible * 9 / 10) << category;

    ASSERT_EQ(scene.header.object_types_size(), scene_size);
    for (const auto& type : scene.header.object_types()) {
      if (symmetric.contains(type.type())) {
        EXPECT_EQ(type.symmetry(), v1::SYMMETRY_AXIAL) << type.type();
        EXPECT_EQ(type.axis().y(), 1.0) << type.type();
      } else {
        EXPECT_EQ(type.symmetry(), v1::SYMMETRY_NONE) << type.type();
      }
    }
  }
}

TEST(ExampleData, QueriesParseWithTheDocumentedObjectCounts) {
  const std::map<std::string, int> expected_counts = {
      {"breakfast_complete.json", 6},   {"breakfast_partial.json", 4},
      {"breakfast_cluttered.json", 17}, {"breakfast_rotated.json", 6},
      {"breakfast_scrambled.json", 6},  {"coffee_and_breakfast.json", 10},
  };
  for (const auto& [name, count] : expected_counts) {
    const auto objects = formats::ParseObjectsJson(ReadFile(kExamplesDir / "queries" / name));
    EXPECT_EQ(static_cast<int>(objects.size()), count) << name;
  }
  const auto partial =
      formats::ParseObjectsJson(ReadFile(kExamplesDir / "queries" / "breakfast_partial.json"));
  for (const auto& object : partial) {
    EXPECT_NE(object.type(), "Cup");
    EXPECT_NE(object.type(), "Spoon");
  }
}

// The world's objects are the two scenes' objects, and the environment knows
// every example type, with the symmetry the demonstrations give it.
TEST(ExampleData, WorldAndEnvironmentCoverEveryExampleType) {
  const auto world =
      formats::ParseObjectsJson(ReadFile(kExamplesDir / "worlds" / "breakfast_kitchen.json"));
  std::set<std::string> world_objects;
  for (const auto& object : world) world_objects.insert(object.type() + "#" + object.id());
  const std::set<std::string> scene_objects = {
      "Placemat#1", "Plate#1", "Cup#1",           "Knife#1",     "Fork#1",
      "Spoon#1",    "Cup#2",   "CoffeeMachine#1", "SugarBowl#1", "MilkJug#1"};
  EXPECT_EQ(world_objects, scene_objects);
  EXPECT_EQ(world.size(), scene_objects.size());

  std::map<std::string, v1::ObjectType> demonstrated;
  for (const auto& scene :
       formats::ParseDemonstrationJson(ReadFile(kExamplesDir / "breakfast.json")))
    for (const auto& type : scene.header.object_types()) demonstrated[type.type()] = type;
  const fs::path env = kExamplesDir / "env";
  const auto database = formats::ParseObjectDatabaseJson(ReadFile(env / "object_database.json"));
  ASSERT_EQ(database.size(), demonstrated.size());
  for (const auto& type : database) {
    ASSERT_TRUE(demonstrated.contains(type.type())) << type.type();
    EXPECT_EQ(type.symmetry(), demonstrated.at(type.type()).symmetry()) << type.type();
    EXPECT_GE(type.normals_size(), 4) << type.type();
  }

  // Mostly free space, some walls and furniture, nothing unknown inside.
  const v1::OccupancyMap map = formats::ParseOccupancyMapJson(ReadFile(env / "lab_map.json"));
  EXPECT_EQ(map.resolution(), 0.05);
  std::size_t free = 0, occupied = 0;
  for (const char cell : map.cells()) {
    free += cell == 0 ? 1 : 0;
    occupied += cell == 100 ? 1 : 0;
  }
  EXPECT_EQ(free + occupied, map.cells().size());
  EXPECT_GT(free, 3 * occupied);
  EXPECT_GT(occupied, 0u);
}

}  // namespace
}  // namespace sightline
