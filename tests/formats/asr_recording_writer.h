#pragma once
// Writes asr_lib_ism recordings for the importer tests, in each schema
// generation as the original recorder created them (docs/formats.md).

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "formats/demonstration_file.h"

namespace sightline::formats::test_util {

enum class AsrSchema {
  kV1Early,  // v1 before the ressourcePath column was added
  kV1,
  kV2,
};

inline std::string AsrSchemaName(AsrSchema schema) {
  switch (schema) {
    case AsrSchema::kV1Early:
      return "V1Early";
    case AsrSchema::kV1:
      return "V1";
    case AsrSchema::kV2:
      return "V2";
  }
  return "?";
}

// A writable SQLite file; test failures are reported, not thrown.
class TestDatabase {
 public:
  explicit TestDatabase(const std::filesystem::path& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK) << sqlite3_errmsg(db_);
  }
  ~TestDatabase() { sqlite3_close(db_); }
  TestDatabase(const TestDatabase&) = delete;
  TestDatabase& operator=(const TestDatabase&) = delete;

  void Exec(const std::string& sql) {
    char* message = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK)
        << (message ? message : "") << " in: " << sql;
    sqlite3_free(message);
  }

  // Runs a prepared statement once with the given text/double parameters.
  template <typename... Values>
  void Insert(const std::string& sql, const Values&... values) {
    sqlite3_stmt* statement = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &statement, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db_) << " in: " << sql;
    int index = 0;
    (Bind(statement, ++index, values), ...);
    EXPECT_EQ(sqlite3_step(statement), SQLITE_DONE) << sqlite3_errmsg(db_);
    sqlite3_finalize(statement);
  }

  void CreateTables(AsrSchema schema) {
    Exec("CREATE TABLE recorded_sets (id INTEGER PRIMARY KEY, patternId INTEGER)");
    Exec("CREATE TABLE recorded_patterns (id INTEGER PRIMARY KEY, name TEXT UNIQUE)");
    const std::string pose = "px FLOAT, py FLOAT, pz FLOAT, qw FLOAT, qx FLOAT, qy FLOAT, qz FLOAT";
    switch (schema) {
      case AsrSchema::kV1Early:
        Exec(
            "CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, observedId TEXT, "
            "setId INTEGER, " +
            pose + ")");
        break;
      case AsrSchema::kV1:
        Exec(
            "CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, observedId TEXT, "
            "setId INTEGER, " +
            pose + ", ressourcePath TEXT)");
        break;
      case AsrSchema::kV2:
        Exec(
            "CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, observedId TEXT, "
            "resourcePath TEXT)");
        Exec(
            "CREATE TABLE recorded_poses (id INTEGER PRIMARY KEY, objectId INTEGER, "
            "setId INTEGER, " +
            pose + ")");
        break;
    }
    // The model tables live in the same file; an importer must ignore them.
    Exec("CREATE TABLE model_objects (id INTEGER PRIMARY KEY, type TEXT UNIQUE)");
    Exec(
        "CREATE TABLE model_patterns (id INTEGER PRIMARY KEY, name TEXT UNIQUE, "
        "expectedMaxWeight INTEGER)");
  }

  // Records one observation into set `set_id` the way the recorder did.
  void AddObservation(AsrSchema schema, long long set_id, const v1::ObjectObservation& object) {
    const v1::Vector3& p = object.pose().position();
    const v1::Quaternion& q = object.pose().orientation();
    if (schema != AsrSchema::kV2) {
      Insert(
          "INSERT INTO recorded_objects (type, observedId, setId, px, py, pz, qw, qx, qy, qz) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          object.type(), object.id(), set_id, p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
      return;
    }
    // v2 keeps one recorded_objects row per (type, observedId).
    auto [it, inserted] = object_rows_.try_emplace({object.type(), object.id()}, 0);
    if (inserted) {
      Insert("INSERT INTO recorded_objects (type, observedId, resourcePath) VALUES (?, ?, '')",
             object.type(), object.id());
      it->second = sqlite3_last_insert_rowid(db_);
    }
    Insert(
        "INSERT INTO recorded_poses (objectId, setId, px, py, pz, qw, qx, qy, qz) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        it->second, set_id, p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
  }

  long long AddPattern(const std::string& name) {
    Insert("INSERT INTO recorded_patterns (name) VALUES (?)", name);
    return sqlite3_last_insert_rowid(db_);
  }

  long long AddSet(long long pattern_id) {
    Insert("INSERT INTO recorded_sets (patternId) VALUES (?)", pattern_id);
    return sqlite3_last_insert_rowid(db_);
  }

 private:
  static void Bind(sqlite3_stmt* statement, int index, const std::string& value) {
    sqlite3_bind_text(statement, index, value.data(), static_cast<int>(value.size()),
                      SQLITE_TRANSIENT);
  }
  static void Bind(sqlite3_stmt* statement, int index, double value) {
    sqlite3_bind_double(statement, index, value);
  }
  static void Bind(sqlite3_stmt* statement, int index, long long value) {
    sqlite3_bind_int64(statement, index, value);
  }

  sqlite3* db_ = nullptr;
  std::map<std::pair<std::string, std::string>, long long> object_rows_;
};

// Writes every upload as a pattern, each snapshot as a set, in order.
inline void WriteAsrRecording(const std::filesystem::path& path,
                              const std::vector<DemonstrationUpload>& uploads, AsrSchema schema) {
  TestDatabase db(path);
  db.CreateTables(schema);
  db.Exec("BEGIN");
  for (const DemonstrationUpload& upload : uploads) {
    const long long pattern_id = db.AddPattern(upload.header.category());
    for (const v1::Snapshot& snapshot : upload.snapshots) {
      const long long set_id = db.AddSet(pattern_id);
      for (const v1::ObjectObservation& object : snapshot.objects()) {
        db.AddObservation(schema, set_id, object);
      }
    }
  }
  db.Exec("COMMIT");
}

}  // namespace sightline::formats::test_util
