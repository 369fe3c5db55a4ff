// The committed example data is what the generator writes, and it reads
// back as the demonstrations and queries examples/README.md describes.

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

namespace sightline {
namespace {

namespace fs = std::filesystem;

const fs::path kExamplesDir = SIGHTLINE_EXAMPLES_DIR;

const char* const kQueryFiles[] = {
    "breakfast_complete.json", "breakfast_partial.json",   "breakfast_cluttered.json",
    "breakfast_rotated.json",  "breakfast_scrambled.json", "coffee_and_breakfast.json",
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
      "'" SIGHTLINE_MAKE_EXAMPLES "' --seed 1 --out '" + out.path().string() + "'";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  std::set<fs::path> written;
  for (const auto& entry : fs::recursive_directory_iterator(out.path())) {
    if (entry.is_regular_file()) written.insert(fs::relative(entry.path(), out.path()));
  }
  std::set<fs::path> expected = {"breakfast.json"};
  for (const char* name : kQueryFiles) expected.insert(fs::path("queries") / name);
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

}  // namespace
}  // namespace sightline
