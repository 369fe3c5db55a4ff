// What the SQLite backend promises beyond the contract: its URL forms, its
// schema bookkeeping, its journal mode and how its failures are reported.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "assertions.h"
#include "raw_sqlite.h"
#include "storage/model_store.h"
#include "storage/sqlite/migrations.h"
#include "temp_dir.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class SqliteStore : public ::testing::Test {
 protected:
  std::string Url() const { return "sqlite://" + Path(); }
  std::string Path() const { return (dir_.path() / "store.db").string(); }

  std::unique_ptr<ModelStore> Open() {
    StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(Url());
    EXPECT_TRUE(IsOk(store));
    return store.ok() ? std::move(*store) : nullptr;
  }

  TempDir dir_;
};

TEST_F(SqliteStore, AbsoluteUrlCreatesTheFile) {
  ASSERT_NE(Open(), nullptr);
  EXPECT_TRUE(std::filesystem::exists(Path()));
}

TEST_F(SqliteStore, RelativeUrlIsRelativeToTheWorkingDirectory) {
  const std::filesystem::path previous = std::filesystem::current_path();
  std::filesystem::current_path(dir_.path());
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore("sqlite://relative.db");
  std::filesystem::current_path(previous);
  ASSERT_TRUE(IsOk(store));
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "relative.db"));
}

TEST_F(SqliteStore, MissingDirectoryIsUnavailable) {
  StatusOr<std::unique_ptr<ModelStore>> store =
      OpenModelStore("sqlite://" + (dir_.path() / "no" / "such" / "dir.db").string());
  EXPECT_TRUE(HasCode(store, Code::kUnavailable));
}

TEST_F(SqliteStore, FileThatIsNoDatabaseIsRefused) {
  std::ofstream(Path()) << "this is a text file, not a database, and long enough to tell";
  EXPECT_TRUE(HasCode(OpenModelStore(Url()), Code::kDataLoss));
}

TEST_F(SqliteStore, UrlWithoutPathIsInvalid) {
  EXPECT_TRUE(HasCode(OpenModelStore("sqlite://"), Code::kInvalidArgument));
}

TEST_F(SqliteStore, UnknownSchemeIsInvalidArgumentNamingTheUrl) {
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore("mysql://db.example/sightline");
  EXPECT_TRUE(HasCode(store, Code::kInvalidArgument));
  EXPECT_THAT(store.status().message(), HasSubstr("mysql://db.example/sightline"));
  EXPECT_TRUE(HasCode(OpenModelStore("/var/lib/sightline.db"), Code::kInvalidArgument));
}

TEST_F(SqliteStore, PostgresqlIsNotAvailableYetAndKeepsItsPassword) {
  StatusOr<std::unique_ptr<ModelStore>> store =
      OpenModelStore("postgresql://sightline:hunter2@db.example:5432/sightline?sslpassword=x2");
  EXPECT_TRUE(HasCode(store, Code::kInvalidArgument));
  EXPECT_THAT(store.status().message(), HasSubstr("PostgreSQL backend not available yet"));
  EXPECT_THAT(store.status().message(), HasSubstr("db.example:5432/sightline"));
  EXPECT_THAT(store.status().message(), Not(HasSubstr("hunter2")));
  EXPECT_THAT(store.status().message(), Not(HasSubstr("x2")));
}

TEST_F(SqliteStore, JournalModeIsWal) {
  ASSERT_NE(Open(), nullptr);
  EXPECT_EQ(RawSqlite(Path()).QueryText("PRAGMA journal_mode"), "wal");
}

TEST_F(SqliteStore, MigrationsAreNumberedOneUpWithoutGaps) {
  int expected = 1;
  for (const sqlite::Migration& migration : sqlite::Migrations()) {
    EXPECT_EQ(migration.version, expected++);
    EXPECT_FALSE(migration.description.empty());
  }
}

TEST_F(SqliteStore, SchemaVersionRecordsEveryMigrationOnce) {
  ASSERT_NE(Open(), nullptr);
  const std::string newest = std::to_string(sqlite::Migrations().back().version);
  RawSqlite raw(Path());
  EXPECT_EQ(raw.QueryText("SELECT COUNT(*) FROM schema_version"),
            std::to_string(sqlite::Migrations().size()));
  EXPECT_EQ(raw.QueryText("SELECT MAX(version) FROM schema_version"), newest);
  for (const char* table : {"demonstrations", "models", "jobs"}) {
    EXPECT_EQ(
        raw.QueryText(std::string("SELECT name FROM sqlite_schema WHERE name = '") + table + "'"),
        table);
  }
}

TEST_F(SqliteStore, ReopeningRunsNoMigrationAgain) {
  {
    std::unique_ptr<ModelStore> store = Open();
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(IsOk(store->PutModel(Model("breakfast", 1))));
  }
  const std::string applied =
      RawSqlite(Path()).QueryText("SELECT group_concat(applied_at_us) FROM schema_version");
  ASSERT_NE(applied, "");

  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(RawSqlite(Path()).QueryText("SELECT group_concat(applied_at_us) FROM schema_version"),
            applied);
  EXPECT_TRUE(IsOk(store->GetModel("breakfast", 1, true)));
}

TEST_F(SqliteStore, SchemaFromANewerBuildIsRefused) {
  ASSERT_NE(Open(), nullptr);
  RawSqlite(Path()).Exec(
      "INSERT INTO schema_version (version, description, applied_at_us)"
      " VALUES (999, 'from the future', 0)");
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(Url());
  EXPECT_TRUE(HasCode(store, Code::kFailedPrecondition));
  EXPECT_THAT(store.status().message(), HasSubstr("999"));
}

TEST_F(SqliteStore, LockedDatabaseIsUnavailableAfterTheBusyTimeout) {
  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  RawSqlite other(Path());
  other.Exec("BEGIN IMMEDIATE");  // another process holds the write lock

  const auto start = std::chrono::steady_clock::now();
  StatusOr<v1::SceneModel> model = store->PutModel(Model("breakfast", 1));
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_TRUE(HasCode(model, Code::kUnavailable));
  EXPECT_GE(waited, std::chrono::seconds(4));  // it waited instead of failing at once
  other.Exec("ROLLBACK");

  EXPECT_TRUE(IsOk(store->PutModel(Model("breakfast", 1))));  // and recovers
}

}  // namespace
}  // namespace sightline::storage::testing
