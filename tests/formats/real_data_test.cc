// The demonstration files and object database of ../shared/data, checked
// against the table in its README.
#include "tests/support/real_data.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "formats/demonstration_file.h"
#include "tests/formats/test_util.h"

namespace sightline::formats {
namespace {

using test_util::ReadFile;

struct ExpectedScene {
  std::string category;
  std::size_t snapshots;
  int min_objects;  // per snapshot
  int max_objects;
};

const std::map<std::string, std::vector<ExpectedScene>>& ExpectedFiles() {
  static const auto* files = new std::map<std::string, std::vector<ExpectedScene>>{
      {"story_1.json",
       {{"Gedeck_Ende", 220, 8, 8},
        {"gedeck", 112, 8, 8},
        {"Gedeck_Schrank_2", 103, 9, 9},
        {"Spuelkorb_3", 117, 10, 10}}},
      {"scene_complex_ab.json", {{"Scene_Complex_A", 97, 10, 10}, {"Scene_Complex_B", 40, 7, 7}}},
      {"breakfast.json", {{"scene_a", 20, 4, 4}, {"scene_b", 20, 5, 5}}},
      {"scene_25th_may.json", {{"scene_a", 51, 7, 7}}},
      {"smacks_coffeebox.json", {{"scene_smacks_coffeebox", 34, 4, 4}}},
      {"vitalis_knaeckebrot.json", {{"scene_vitalis_knaeckebrot", 37, 4, 5}}},
      {"office_markers.json", {{"office2016", 51, 4, 4}}},
  };
  return *files;
}

TEST(RealDemonstrations, EveryFileMatchesTheReadme) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  std::set<std::string> seen;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir / "demonstrations")) {
    if (entry.path().extension() != ".json") continue;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    seen.insert(name);
    const auto uploads = ParseDemonstrationJson(ReadFile(entry.path()));
    const auto expected = ExpectedFiles().find(name);
    ASSERT_NE(expected, ExpectedFiles().end()) << "file not in the README table";
    ASSERT_EQ(uploads.size(), expected->second.size());
    for (std::size_t s = 0; s < uploads.size(); ++s) {
      const ExpectedScene& scene = expected->second[s];
      SCOPED_TRACE(scene.category);
      EXPECT_EQ(uploads[s].header.category(), scene.category);
      EXPECT_THAT(uploads[s].header.source(), ::testing::StartsWith("asr-ros/"));
      ASSERT_EQ(uploads[s].snapshots.size(), scene.snapshots);
      for (const v1::Snapshot& snapshot : uploads[s].snapshots) {
        EXPECT_GE(snapshot.objects_size(), scene.min_objects);
        EXPECT_LE(snapshot.objects_size(), scene.max_objects);
        for (const v1::ObjectObservation& object : snapshot.objects()) {
          EXPECT_FALSE(object.type().empty());
          EXPECT_EQ(object.confidence(), 1.0);
        }
      }
    }
  }
  std::set<std::string> listed;
  for (const auto& [name, scenes] : ExpectedFiles()) listed.insert(name);
  EXPECT_EQ(seen, listed);
}

TEST(RealDemonstrations, Story1HasTheDocumentedTypes) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  const auto uploads = ParseDemonstrationJson(ReadFile(data_dir / "demonstrations/story_1.json"));
  std::set<std::string> types;
  for (const auto& upload : uploads) {
    for (const auto& snapshot : upload.snapshots) {
      for (const auto& object : snapshot.objects()) types.insert(object.type());
    }
  }
  const std::set<std::string> expected = {"Cup",      "PlateDeep", "marker_0", "marker_1",
                                          "marker_2", "marker_3",  "marker_4", "marker_5",
                                          "marker_6", "marker_9"};
  EXPECT_EQ(types, expected);
}

TEST(RealDemonstrations, RewriteIsLossless) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  const auto uploads = ParseDemonstrationJson(ReadFile(data_dir / "demonstrations/story_1.json"));
  EXPECT_TRUE(
      test_util::SameUploads(uploads, ParseDemonstrationJson(WriteDemonstrationJson(uploads))));
}

TEST(RealObjectDatabase, SymmetryOfKnownTypes) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  const auto types = ParseObjectDatabaseJson(ReadFile(data_dir / "env/object_database.json"));
  std::map<std::string, v1::ObjectType> by_type;
  for (const auto& object_type : types) {
    EXPECT_TRUE(by_type.emplace(object_type.type(), object_type).second)
        << "duplicate " << object_type.type();
  }
  for (const char* axial : {"Cup", "PlateDeep"}) {
    ASSERT_TRUE(by_type.count(axial)) << axial;
    EXPECT_EQ(by_type[axial].symmetry(), v1::SYMMETRY_AXIAL) << axial;
    EXPECT_EQ(by_type[axial].axis().y(), 1.0) << axial;
  }
  for (const char* none : {"marker_1", "Smacks", "Amicelli"}) {
    ASSERT_TRUE(by_type.count(none)) << none;
    EXPECT_EQ(by_type[none].symmetry(), v1::SYMMETRY_NONE) << none;
  }
  // 71 entries; Amicelli, Smacks and VitalisSchoko appear under two recognizers.
  EXPECT_EQ(types.size(), 68u);
}

}  // namespace
}  // namespace sightline::formats
