#include "formats/asr_recording.h"

#include <array>
#include <filesystem>
#include <initializer_list>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "formats/sqlite_reader.h"

// asr_lib_ism's recorder wrote two layouts of the recorded_* tables
// (docs/formats.md, "asr-ros recordings"):
//   schema v1: recorded_objects holds one row per observation, with setId and
//              the pose (px..qz) inline;
//   schema v2: recorded_objects holds one row per distinct (type, observedId)
//              and recorded_poses one row per observation (objectId, setId,
//              px..qz).
// Both share recorded_sets(id, patternId) and recorded_patterns(id, name). The
// generation is told by the presence of recorded_poses, and the columns each
// one needs are checked with PRAGMA table_info before anything is read.

namespace sightline::formats {
namespace {

using internal::SqliteReader;
using internal::SqliteStatement;

constexpr const char* kPoseColumns[] = {"px", "py", "pz", "qw", "qx", "qy", "qz"};

enum class Schema { kV1, kV2 };

// A column's value for an error message.
std::string Shown(const SqliteStatement& row, int column) {
  return row.IsNull(column) ? "NULL" : row.Text(column);
}

class RecordingError {
 public:
  explicit RecordingError(std::string path) : path_(std::move(path)) {}
  // The file is something else: not our data, or a tool we do not know.
  [[noreturn]] void NotARecording(const std::string& reason) const {
    throw FormatError(path_ + ": not an asr-ros recording: " + reason);
  }
  // The file is a recording, but its rows contradict each other.
  [[noreturn]] void Inconsistent(const std::string& reason) const {
    throw FormatError(path_ + ": inconsistent asr-ros recording: " + reason);
  }

 private:
  std::string path_;
};

void RequireColumns(SqliteReader& db, const RecordingError& error, const std::string& table,
                    std::initializer_list<const char*> names) {
  const std::set<std::string> columns = db.ColumnNames(table);
  for (const char* name : names) {
    if (!columns.count(name)) error.NotARecording("table " + table + " has no column " + name);
  }
}

Schema DetectSchema(SqliteReader& db, const RecordingError& error) {
  const std::set<std::string> tables = db.TableNames();
  for (const char* table : {"recorded_patterns", "recorded_sets", "recorded_objects"}) {
    if (!tables.count(table)) error.NotARecording(std::string("missing table ") + table);
  }
  RequireColumns(db, error, "recorded_patterns", {"id", "name"});
  RequireColumns(db, error, "recorded_sets", {"id", "patternId"});
  if (tables.count("recorded_poses")) {
    RequireColumns(db, error, "recorded_objects", {"id", "type", "observedId"});
    RequireColumns(db, error, "recorded_poses",
                   {"id", "objectId", "setId", "px", "py", "pz", "qw", "qx", "qy", "qz"});
    return Schema::kV2;
  }
  // Without recorded_poses only a v1 recorded_objects, poses inline, will do.
  if (!db.ColumnNames("recorded_objects").count("setId")) {
    error.NotARecording("missing table recorded_poses");
  }
  RequireColumns(db, error, "recorded_objects",
                 {"id", "type", "observedId", "setId", "px", "py", "pz", "qw", "qx", "qy", "qz"});
  return Schema::kV1;
}

// Reads the pose columns starting at `first`, in kPoseColumns order. NULL or
// text where a number belongs is an error: reading it as 0 (what the original
// did) would turn a damaged row into a plausible-looking pose.
v1::Pose ReadPose(const SqliteStatement& row, int first, const std::string& row_name,
                  const RecordingError& error) {
  std::array<double, std::size(kPoseColumns)> values{};
  for (int i = 0; i < static_cast<int>(values.size()); ++i) {
    if (!row.IsNumber(first + i)) {
      error.Inconsistent(row_name + ": " + kPoseColumns[i] + " is not a number");
    }
    values[i] = row.Double(first + i);
  }
  v1::Pose pose;
  pose.mutable_position()->set_x(values[0]);
  pose.mutable_position()->set_y(values[1]);
  pose.mutable_position()->set_z(values[2]);
  pose.mutable_orientation()->set_w(values[3]);
  pose.mutable_orientation()->set_x(values[4]);
  pose.mutable_orientation()->set_y(values[5]);
  pose.mutable_orientation()->set_z(values[6]);
  return pose;
}

}  // namespace

std::vector<DemonstrationUpload> ImportAsrRecording(const std::string& path) {
  const RecordingError error(path);
  SqliteReader db(path);
  const Schema schema = DetectSchema(db, error);
  const std::string source = "asr-ros recording " + std::filesystem::path(path).filename().string();

  // Categories in pattern id order: the order they were recorded in.
  std::vector<DemonstrationUpload> uploads;
  std::map<std::int64_t, std::size_t> upload_of_pattern;
  SqliteStatement patterns = db.Prepare("SELECT id, name FROM recorded_patterns ORDER BY id");
  while (patterns.Step()) {
    DemonstrationUpload& upload = uploads.emplace_back();
    upload.header.set_category(patterns.Text(1));
    upload.header.set_source(source);
    upload_of_pattern[patterns.Int(0)] = uploads.size() - 1;
  }

  // Snapshots in set id order; a set without observations stays an empty
  // snapshot, as in the original's RecordedPattern.
  struct SnapshotRef {
    std::size_t upload;
    std::size_t snapshot;
  };
  std::map<std::int64_t, SnapshotRef> snapshot_of_set;
  SqliteStatement sets = db.Prepare("SELECT id, patternId FROM recorded_sets ORDER BY id");
  while (sets.Step()) {
    // IsNull before Int: reading NULL as a number converts it, after which
    // SQLite no longer reports the column's type reliably.
    const bool no_pattern = sets.IsNull(1);
    const auto upload = upload_of_pattern.find(no_pattern ? 0 : sets.Int(1));
    if (no_pattern || upload == upload_of_pattern.end()) {
      error.Inconsistent("recorded_sets id " + sets.Text(0) + ": patternId " + Shown(sets, 1) +
                         " is not in recorded_patterns");
    }
    std::vector<v1::Snapshot>& snapshots = uploads[upload->second].snapshots;
    snapshots.emplace_back();
    snapshot_of_set[sets.Int(0)] = {upload->second, snapshots.size() - 1};
  }

  // Objects in row id order, i.e. as the recorder inserted them. Columns: row
  // id, setId, objectId, the matching recorded_objects id (v2: NULL if the
  // reference dangles), type, observedId, pose.
  const std::string table = schema == Schema::kV2 ? "recorded_poses" : "recorded_objects";
  SqliteStatement rows = db.Prepare(
      schema == Schema::kV2
          ? "SELECT p.id, p.setId, p.objectId, o.id, o.type, o.observedId, p.px, p.py, p.pz, "
            "p.qw, p.qx, p.qy, p.qz FROM recorded_poses p "
            "LEFT JOIN recorded_objects o ON o.id = p.objectId ORDER BY p.id"
          : "SELECT id, setId, id, id, type, observedId, px, py, pz, qw, qx, qy, qz "
            "FROM recorded_objects ORDER BY id");
  while (rows.Step()) {
    const std::string row_name = table + " id " + rows.Text(0);
    if (rows.IsNull(3)) {
      error.Inconsistent(row_name + ": objectId " + Shown(rows, 2) + " is not in recorded_objects");
    }
    const bool no_set = rows.IsNull(1);
    const auto snapshot = snapshot_of_set.find(no_set ? 0 : rows.Int(1));
    if (no_set || snapshot == snapshot_of_set.end()) {
      error.Inconsistent(row_name + ": setId " + Shown(rows, 1) + " is not in recorded_sets");
    }
    v1::ObjectObservation& object =
        *uploads[snapshot->second.upload].snapshots[snapshot->second.snapshot].add_objects();
    object.set_type(rows.Text(4));
    object.set_id(rows.Text(5));
    *object.mutable_pose() = ReadPose(rows, 6, row_name, error);
    // Not recorded; 1.0 is the original's default, as in the converted JSON files.
    object.set_confidence(1.0);
  }
  return uploads;
}

}  // namespace sightline::formats
