#include "formats/asr_recording.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/formats/asr_recording_writer.h"
#include "tests/formats/test_util.h"
#include "tests/support/real_data.h"

namespace sightline::formats {
namespace {

using test_util::AsrSchema;
using test_util::FormatErrorOf;
using test_util::Observation;
using test_util::SameUploads;
using test_util::TestDatabase;
using ::testing::HasSubstr;

class TempDir {
 public:
  TempDir() {
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(test->test_suite_name()) + "." + test->name();
    for (char& c : name) {
      if (c == '/') c = '_';  // parameterized test names contain slashes
    }
    path_ = std::filesystem::path(::testing::TempDir()) / ("sightline_formats_" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

std::string ImportError(const std::filesystem::path& path) {
  return FormatErrorOf([&] { ImportAsrRecording(path.string()); });
}

class AsrRecordingSchemas : public ::testing::TestWithParam<AsrSchema> {
 protected:
  TempDir dir_;
};

// Two categories with interleaved sets, an object missing from one set, and
// an object type shared by both categories.
TEST_P(AsrRecordingSchemas, ImportsPatternsSetsAndPoses) {
  const AsrSchema schema = GetParam();
  const v1::ObjectObservation cup1 = Observation("Cup", "011", 0.5, -0.25, 0.75, 1, 0, 0, 0, 1);
  const v1::ObjectObservation plate1 =
      Observation("PlateDeep", "021", 0.1, 0.2, 0.3, 0.5, 0.5, -0.5, 0.5, 1);
  const v1::ObjectObservation cup2 = Observation("Cup", "011", 1e-9, 2, 3, 0, 1, 0, 0, 1);
  const v1::ObjectObservation cup3 = Observation("Cup", "011", -4, -5, -6, 0, 0, 0, 2, 1);
  const std::filesystem::path path = dir_ / "synthetic.sqlite";
  {
    TestDatabase db(path);
    db.CreateTables(schema);
    const long long gedeck = db.AddPattern("gedeck");
    const long long cupboard = db.AddPattern("cupboard");
    const long long set1 = db.AddSet(gedeck);
    const long long set2 = db.AddSet(cupboard);
    const long long set3 = db.AddSet(gedeck);
    db.AddObservation(schema, set1, cup1);
    db.AddObservation(schema, set1, plate1);
    db.AddObservation(schema, set2, cup2);
    db.AddObservation(schema, set3, cup3);  // the plate is missing from this set
  }

  std::vector<DemonstrationUpload> expected(2);
  expected[0].header.set_category("gedeck");
  expected[0].header.set_source("asr-ros recording synthetic.sqlite");
  expected[0].snapshots.resize(2);
  *expected[0].snapshots[0].add_objects() = cup1;
  *expected[0].snapshots[0].add_objects() = plate1;
  *expected[0].snapshots[1].add_objects() = cup3;
  expected[1].header.set_category("cupboard");
  expected[1].header.set_source("asr-ros recording synthetic.sqlite");
  expected[1].snapshots.resize(1);
  *expected[1].snapshots[0].add_objects() = cup2;

  EXPECT_TRUE(SameUploads(expected, ImportAsrRecording(path.string())));
}

TEST_P(AsrRecordingSchemas, KeepsEmptySetsAndPatterns) {
  const AsrSchema schema = GetParam();
  const std::filesystem::path path = dir_ / "empty.sqlite";
  {
    TestDatabase db(path);
    db.CreateTables(schema);
    db.AddSet(db.AddPattern("one_empty_set"));
    db.AddPattern("no_sets");
  }
  const auto uploads = ImportAsrRecording(path.string());
  ASSERT_EQ(uploads.size(), 2u);
  ASSERT_EQ(uploads[0].snapshots.size(), 1u);
  EXPECT_EQ(uploads[0].snapshots[0].objects_size(), 0);
  EXPECT_EQ(uploads[1].header.category(), "no_sets");
  EXPECT_TRUE(uploads[1].snapshots.empty());
}

TEST_P(AsrRecordingSchemas, RejectsInconsistentRows) {
  const AsrSchema schema = GetParam();
  const std::string poses = schema == AsrSchema::kV2 ? "recorded_poses" : "recorded_objects";
  const v1::ObjectObservation cup = Observation("Cup", "1", 0, 0, 0, 1, 0, 0, 0);
  {
    const std::filesystem::path path = dir_ / "orphan_pose.sqlite";
    TestDatabase db(path);
    db.CreateTables(schema);
    db.AddSet(db.AddPattern("p"));
    db.AddObservation(schema, 7, cup);
    EXPECT_EQ(ImportError(path), path.string() + ": inconsistent asr-ros recording: " + poses +
                                     " id 1: setId 7 is not in recorded_sets");
  }
  {
    const std::filesystem::path path = dir_ / "orphan_set.sqlite";
    TestDatabase db(path);
    db.CreateTables(schema);
    db.AddSet(3);
    EXPECT_EQ(ImportError(path), path.string() +
                                     ": inconsistent asr-ros recording: recorded_sets id 1: "
                                     "patternId 3 is not in recorded_patterns");
  }
  {
    const std::filesystem::path path = dir_ / "null_quaternion.sqlite";
    TestDatabase db(path);
    db.CreateTables(schema);
    db.AddObservation(schema, db.AddSet(db.AddPattern("p")), cup);
    db.Exec("UPDATE " + poses + " SET qw = NULL");
    EXPECT_EQ(ImportError(path), path.string() + ": inconsistent asr-ros recording: " + poses +
                                     " id 1: qw is not a number");
  }
}

INSTANTIATE_TEST_SUITE_P(AllGenerations, AsrRecordingSchemas,
                         ::testing::Values(AsrSchema::kV1Early, AsrSchema::kV1, AsrSchema::kV2),
                         [](const auto& info) { return test_util::AsrSchemaName(info.param); });

TEST(AsrRecording, RejectsDanglingObjectReference) {
  TempDir dir;
  const std::filesystem::path path = dir / "dangling.sqlite";
  TestDatabase db(path);
  db.CreateTables(AsrSchema::kV2);
  db.Insert(
      "INSERT INTO recorded_poses (objectId, setId, px, py, pz, qw, qx, qy, qz) "
      "VALUES (42, ?, 0, 0, 0, 1, 0, 0, 0)",
      db.AddSet(db.AddPattern("p")));
  EXPECT_EQ(ImportError(path), path.string() +
                                   ": inconsistent asr-ros recording: recorded_poses id 1: "
                                   "objectId 42 is not in recorded_objects");
}

TEST(AsrRecording, RejectsFilesThatAreNotRecordings) {
  TempDir dir;
  const std::filesystem::path garbage = dir / "garbage.sqlite";
  {
    std::ofstream out(garbage, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>((i * 7919) % 251));
  }
  EXPECT_EQ(ImportError(garbage), garbage.string() + ": not an SQLite database");

  const std::filesystem::path json = dir / "demo.json";
  std::ofstream(json) << R"({"category":"c","snapshots":[]})";
  EXPECT_EQ(ImportError(json), json.string() + ": not an SQLite database");

  const std::filesystem::path missing = dir / "missing.sqlite";
  EXPECT_THAT(ImportError(missing), ::testing::StartsWith(missing.string() + ": cannot open: "));
  EXPECT_FALSE(std::filesystem::exists(missing)) << "import must not create files";

  const std::filesystem::path empty = dir / "empty.sqlite";
  std::ofstream{empty};
  EXPECT_EQ(ImportError(empty),
            empty.string() + ": not an asr-ros recording: missing table recorded_patterns");

  const std::filesystem::path other = dir / "other.sqlite";
  TestDatabase(other).Exec("CREATE TABLE model_votes (id INTEGER PRIMARY KEY)");
  EXPECT_EQ(ImportError(other),
            other.string() + ": not an asr-ros recording: missing table recorded_patterns");
}

TEST(AsrRecording, RejectsIncompleteSchemas) {
  TempDir dir;
  const std::filesystem::path no_poses = dir / "no_poses.sqlite";
  {
    TestDatabase db(no_poses);
    db.CreateTables(AsrSchema::kV2);
    db.Exec("DROP TABLE recorded_poses");
  }
  EXPECT_EQ(ImportError(no_poses),
            no_poses.string() + ": not an asr-ros recording: missing table recorded_poses");

  const std::filesystem::path no_column = dir / "no_column.sqlite";
  {
    TestDatabase db(no_column);
    db.CreateTables(AsrSchema::kV1);
    db.Exec("ALTER TABLE recorded_objects DROP COLUMN qz");
  }
  EXPECT_EQ(
      ImportError(no_column),
      no_column.string() + ": not an asr-ros recording: table recorded_objects has no column qz");
}

// No real recording is available as SQLite; the converted JSON files are
// written back into each schema generation and must import to the same data.
TEST(AsrRecordingRealData, JsonWrittenAsRecordingImportsUnchanged) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  TempDir dir;
  const std::pair<const char*, AsrSchema> cases[] = {
      {"breakfast", AsrSchema::kV2},
      {"scene_complex_ab", AsrSchema::kV1},
  };
  for (const auto& [name, schema] : cases) {
    SCOPED_TRACE(name);
    std::vector<DemonstrationUpload> expected = ParseDemonstrationJson(
        test_util::ReadFile(data_dir / "demonstrations" / (std::string(name) + ".json")));
    const std::filesystem::path path = dir / (std::string(name) + ".sqlite");
    test_util::WriteAsrRecording(path, expected, schema);
    for (DemonstrationUpload& upload : expected) {
      upload.header.set_source("asr-ros recording " + std::string(name) + ".sqlite");
    }
    EXPECT_TRUE(SameUploads(expected, ImportAsrRecording(path.string())));
  }
}

}  // namespace
}  // namespace sightline::formats
