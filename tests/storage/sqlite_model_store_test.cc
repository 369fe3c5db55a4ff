// What the SQLite backend promises beyond the contract: its URL forms, its
// schema bookkeeping, its journal mode and how its failures are reported.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>

#include "assertions.h"
#include "raw_sqlite.h"
#include "storage/model_store.h"
#include "storage/records.h"
#include "storage/sqlite/migrations.h"
#include "storage/store_check.h"
#include "temp_dir.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

// "1,2,...,n": an upgraded store has run every migration this build has, once.
std::string EveryMigrationVersion() {
  std::string versions;
  for (const sqlite::Migration& migration : sqlite::Migrations()) {
    versions += (versions.empty() ? "" : ",") + std::to_string(migration.version);
  }
  return versions;
}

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

// Issue 18, item 11: an empty file opened as a new store, hiding that the
// store had lost its content.
TEST_F(SqliteStore, AnEmptyFileIsRefusedAndLeftEmpty) {
  std::ofstream(Path()).flush();
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(Url());
  EXPECT_TRUE(HasCode(store, Code::kFailedPrecondition));
  EXPECT_THAT(store.status().message(), HasSubstr(Path() + " is an empty file (0 bytes)"));
  EXPECT_EQ(std::filesystem::file_size(Path()), 0u);
}

TEST_F(SqliteStore, AnotherProgramsDatabaseIsRefusedAndGetsNoTables) {
  std::ofstream(Path()).flush();
  RawSqlite(Path()).Exec("CREATE TABLE inventory (item TEXT)");
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(Url());
  EXPECT_TRUE(HasCode(store, Code::kFailedPrecondition));
  EXPECT_THAT(store.status().message(), HasSubstr("not a Sightline store"));
  EXPECT_THAT(store.status().message(), HasSubstr("inventory"));
  EXPECT_EQ(RawSqlite(Path()).QueryText("SELECT group_concat(name) FROM sqlite_master"),
            "inventory");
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

TEST_F(SqliteStore, UnreachablePostgresqlIsUnavailableNamingTheUrlWithoutItsPassword) {
  // Port 1 on loopback refuses at once: nothing listens there.
  StatusOr<std::unique_ptr<ModelStore>> store =
      OpenModelStore("postgresql://sightline:hunter2@127.0.0.1:1/sightline?sslpassword=x2");
  EXPECT_TRUE(HasCode(store, Code::kUnavailable));
  EXPECT_THAT(store.status().message(), HasSubstr("127.0.0.1:1/sightline"));
  EXPECT_THAT(store.status().message(), Not(HasSubstr("hunter2")));
  EXPECT_THAT(store.status().message(), Not(HasSubstr("x2")));
  EXPECT_TRUE(HasCode(OpenModelStore("postgresql://127.0.0.1:1/x", {.pool_size = 0}),
                      Code::kInvalidArgument));
}

TEST_F(SqliteStore, CheckStoreFindsACounterBelowAStoredVersion) {
  {
    std::unique_ptr<ModelStore> store = Open();
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(IsOk(store->PutModel(kDefaultNamespace, Model("breakfast", 1))));
    ASSERT_TRUE(IsOk(store->PutModel(kDefaultNamespace, Model("breakfast", 2))));
    ASSERT_TRUE(IsOk(CheckStore(*store, [](const v1::StoreRecord&) {})));
  }
  RawSqlite(Path()).Exec("UPDATE model_names SET last_version = 1 WHERE name = 'breakfast'");
  std::unique_ptr<ModelStore> store = Open();
  const Status status = CheckStore(*store, [](const v1::StoreRecord&) {});
  EXPECT_TRUE(HasCode(status, Code::kDataLoss));
  EXPECT_THAT(status.message(),
              HasSubstr("model breakfast (namespace default): version 2 is stored but the"
                        " counter is at 1"));

  RawSqlite(Path()).Exec("DELETE FROM model_names");
  EXPECT_THAT(CheckStore(*store, [](const v1::StoreRecord&) {}).message(),
              HasSubstr("has no version counter"));
}

TEST_F(SqliteStore, CheckStoreFindsADamagedPageOfTheFile) {
  {
    std::unique_ptr<ModelStore> store = Open();
    ASSERT_NE(store, nullptr);
    for (int seed = 1; seed <= 40; ++seed)
      ASSERT_TRUE(IsOk(store->PutModel(kDefaultNamespace, Model("m", seed, 50))));
  }  // closed: the write-ahead log is checkpointed into the file
  const std::uintmax_t size = std::filesystem::file_size(Path());
  const std::uintmax_t page = 4096;
  ASSERT_GE(size, 8 * page);
  {
    // A failing disk: the first bytes of a page in the middle (its b-tree
    // header, or an overflow page's next-page number) become 0xff.
    std::fstream file(Path(), std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>(size / page / 2 * page));
    const std::string garbage(8, '\xff');
    file.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  const Status status = CheckStore(*store, [](const v1::StoreRecord&) {});
  EXPECT_TRUE(HasCode(status, Code::kDataLoss)) << status.message();
  EXPECT_THAT(status.message(), HasSubstr("SQLite integrity check"));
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
  for (const char* table : {"demonstrations", "models", "jobs", "model_names", "environments",
                            "environment_names", "search_sessions", "tokens"}) {
    EXPECT_EQ(
        raw.QueryText(std::string("SELECT name FROM sqlite_schema WHERE name = '") + table + "'"),
        table);
  }
}

TEST_F(SqliteStore, ReopeningRunsNoMigrationAgain) {
  {
    std::unique_ptr<ModelStore> store = Open();
    ASSERT_NE(store, nullptr);
    ASSERT_TRUE(IsOk(store->PutModel(kDefaultNamespace, Model("breakfast", 1))));
  }
  const std::string applied =
      RawSqlite(Path()).QueryText("SELECT group_concat(applied_at_us) FROM schema_version");
  ASSERT_NE(applied, "");

  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(RawSqlite(Path()).QueryText("SELECT group_concat(applied_at_us) FROM schema_version"),
            applied);
  EXPECT_TRUE(IsOk(store->GetModel(kDefaultNamespace, "breakfast", 1, true)));
}

// An SQL blob literal of `bytes`.
std::string BlobLiteral(std::string_view bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string literal = "X'";
  for (const char c : bytes) {
    const auto byte = static_cast<unsigned char>(c);
    literal += kDigits[byte >> 4];
    literal += kDigits[byte & 0xf];
  }
  return literal + "'";
}

// A database file as a Sightline build with schema version 1 left it:
// migration 1 alone, and rows in the form that build wrote them.
class SqliteV1Database : public SqliteStore {
 protected:
  static constexpr int64_t kCreatedUs = 1'700'000'000'000'000;

  void SetUp() override {
    std::ofstream(Path()).flush();  // an empty file is an empty database
    RawSqlite raw(Path());
    raw.Exec("PRAGMA journal_mode = WAL");
    raw.Exec(
        "CREATE TABLE schema_version (version INTEGER PRIMARY KEY, description TEXT NOT NULL,"
        " applied_at_us INTEGER NOT NULL)");
    ASSERT_EQ(sqlite::Migrations()[0].version, 1);
    raw.Exec(std::string(sqlite::Migrations()[0].sql));
    raw.Exec("INSERT INTO schema_version VALUES (1, '" +
             std::string(sqlite::Migrations()[0].description) + "', 1)");
  }

  // Writes `name` version `version` as PutModel did; returns it as
  // GetModel(full) reads it back.
  v1::SceneModel InsertModel(const std::string& name, int64_t version, int seed) {
    v1::SceneModel model = Model(name, seed);
    model.set_version(version);
    const std::string bytes = *ModelChecksumBytes(model);
    model.set_sha256(*Sha256Hex(bytes));
    *model.mutable_created_at() = MicrosToTimestamp(kCreatedUs + version);
    RawSqlite(Path()).Exec(
        "INSERT INTO models (name, version, created_at_us, sha256, bytes)"
        " VALUES ('" +
        name + "', " + std::to_string(version) + ", " + std::to_string(kCreatedUs + version) +
        ", '" + model.sha256() + "', " + BlobLiteral(bytes) + ")");
    model.set_namespace_(std::string(kDefaultNamespace));  // where the upgrade puts it
    return model;
  }

  // Writes `demo` as PutDemonstration did; returns it as GetDemonstration
  // without snapshots reads it back.
  v1::Demonstration InsertDemonstration(const std::string& id, const v1::Demonstration& demo) {
    v1::SnapshotBatch batch;
    *batch.mutable_snapshots() = demo.snapshots();
    const std::string snapshots = *DeterministicBytes(batch);
    v1::Demonstration stored = WithoutSnapshots(demo);
    stored.set_id(id);
    stored.set_snapshot_count(demo.snapshots_size());
    stored.set_object_count(CountObjects(demo));
    stored.set_sha256(*Sha256Hex(snapshots));
    *stored.mutable_created_at() = MicrosToTimestamp(kCreatedUs);
    RawSqlite(Path()).Exec(
        "INSERT INTO demonstrations (id, category, source, idempotency_key, object_types,"
        " snapshot_count, object_count, sha256, created_at_us, snapshots) VALUES ('" +
        id + "', '" + demo.category() + "', '" + demo.source() + "', '" + demo.idempotency_key() +
        "', " + BlobLiteral(*ObjectTypesBytes(demo)) + ", " +
        std::to_string(stored.snapshot_count()) + ", " + std::to_string(stored.object_count()) +
        ", '" + stored.sha256() + "', " + std::to_string(kCreatedUs) + ", " +
        BlobLiteral(snapshots) + ")");
    stored.set_namespace_(std::string(kDefaultNamespace));
    return stored;
  }

  // Writes a queued learning job as CreateJob did.
  v1::Job InsertJob(const std::string& id, const std::string& category) {
    v1::Job job = LearnJob(category);
    job.set_id(id);
    job.set_state(v1::JOB_STATE_QUEUED);
    *job.mutable_created_at() = MicrosToTimestamp(kCreatedUs);
    RawSqlite(Path()).Exec(
        "INSERT INTO jobs (id, category, state, job, created_at_us, updated_at_us) VALUES ('" + id +
        "', '" + category + "', " + std::to_string(int{v1::JOB_STATE_QUEUED}) + ", " +
        BlobLiteral(*DeterministicBytes(job)) + ", " + std::to_string(kCreatedUs) + ", " +
        std::to_string(kCreatedUs) + ")");
    job.set_namespace_(std::string(kDefaultNamespace));
    return job;
  }

  std::string Counters() {
    return RawSqlite(Path()).QueryText(
        "SELECT group_concat(name || '=' || last_version, ',')"
        " FROM (SELECT * FROM model_names ORDER BY name)");
  }
};

TEST_F(SqliteV1Database, UpgradeKeepsEveryRecordAndContinuesEachNamesNumbering) {
  const v1::SceneModel breakfast_1 = InsertModel("breakfast", 1, 1);
  const v1::SceneModel breakfast_2 = InsertModel("breakfast", 2, 2);
  const v1::SceneModel breakfast_4 = InsertModel("breakfast", 4, 4);  // 3 was deleted
  const v1::SceneModel dinner_1 = InsertModel("dinner", 1, 5);
  const v1::Demonstration demo =
      InsertDemonstration("demo-00000000000000a1", Demo("breakfast", 3, 1, "upload-7"));
  const v1::Job job = InsertJob("job-00000000000000b1", "breakfast");

  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  RawSqlite raw(Path());
  EXPECT_EQ(raw.QueryText("SELECT group_concat(version) FROM schema_version ORDER BY version"),
            EveryMigrationVersion());
  EXPECT_EQ(raw.QueryText("SELECT applied_at_us FROM schema_version WHERE version = 1"), "1");
  EXPECT_EQ(Counters(), "breakfast=4,dinner=1");  // seeded from the rows

  // Everything written under version 1 reads back unchanged.
  for (const v1::SceneModel* model : {&breakfast_1, &breakfast_2, &breakfast_4, &dinner_1}) {
    StatusOr<v1::SceneModel> got =
        store->GetModel(kDefaultNamespace, model->name(), model->version(), true);
    ASSERT_TRUE(IsOk(got));
    EXPECT_TRUE(ProtoEqual(*model, *got));
  }
  StatusOr<std::map<std::string, int64_t>> latest = store->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_EQ(*latest, (std::map<std::string, int64_t>{{"breakfast", 4}, {"dinner", 1}}));
  StatusOr<v1::Demonstration> demo_again =
      store->GetDemonstration(kDefaultNamespace, demo.id(), true);
  ASSERT_TRUE(IsOk(demo_again));
  EXPECT_TRUE(ProtoEqual(demo, WithoutSnapshots(*demo_again)));
  EXPECT_EQ(demo_again->snapshots_size(), 3);
  StatusOr<v1::Job> job_again = store->GetJob(kDefaultNamespace, job.id());
  ASSERT_TRUE(IsOk(job_again));
  EXPECT_TRUE(ProtoEqual(job, *job_again));
  // They all went to the default namespace: another one sees none of them.
  EXPECT_TRUE(HasCode(store->GetModel("team-b", "breakfast", 0, false), Code::kNotFound));
  EXPECT_TRUE(HasCode(store->GetDemonstration("team-b", demo.id(), false), Code::kNotFound));
  EXPECT_TRUE(HasCode(store->GetJob("team-b", job.id()), Code::kNotFound));

  // An old upload's key still works, with the whole upload compared.
  StatusOr<v1::Demonstration> retry =
      store->PutDemonstration(kDefaultNamespace, Demo("breakfast", 3, 1, "upload-7"));
  ASSERT_TRUE(IsOk(retry));
  EXPECT_TRUE(ProtoEqual(demo, *retry));
  EXPECT_TRUE(HasCode(store->PutDemonstration(kDefaultNamespace, Demo("dinner", 3, 1, "upload-7")),
                      Code::kAlreadyExists));

  // Numbering continues after the newest surviving version, then follows the counter.
  StatusOr<v1::SceneModel> breakfast_5 = store->PutModel(kDefaultNamespace, Model("breakfast", 6));
  ASSERT_TRUE(IsOk(breakfast_5));
  EXPECT_EQ(breakfast_5->version(), 5);
  StatusOr<v1::SceneModel> dinner_2 = store->PutModel(kDefaultNamespace, Model("dinner", 7));
  ASSERT_TRUE(IsOk(dinner_2));
  EXPECT_EQ(dinner_2->version(), 2);
  ASSERT_TRUE(IsOk(store->DeleteModel(kDefaultNamespace, "breakfast", 5)));
  StatusOr<v1::SceneModel> breakfast_6 = store->PutModel(kDefaultNamespace, Model("breakfast", 8));
  ASSERT_TRUE(IsOk(breakfast_6));
  EXPECT_EQ(breakfast_6->version(), 6);
  EXPECT_EQ(Counters(), "breakfast=6,dinner=2");
}

TEST_F(SqliteV1Database, EmptyDatabaseUpgradesAndNumbersFromOne) {
  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  EXPECT_EQ(Counters(), "");
  StatusOr<v1::SceneModel> model = store->PutModel(kDefaultNamespace, Model("breakfast", 1));
  ASSERT_TRUE(IsOk(model));
  EXPECT_EQ(model->version(), 1);
}

TEST_F(SqliteV1Database, UpgradeThenDeleteEverythingKeepsTheSeededCount) {
  InsertModel("breakfast", 1, 1);
  InsertModel("breakfast", 2, 2);
  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  ASSERT_TRUE(IsOk(store->DeleteModel(kDefaultNamespace, "breakfast", 0)));
  store.reset();

  store = Open();  // reopening runs no migration again, so nothing reseeds
  ASSERT_NE(store, nullptr);
  StatusOr<v1::SceneModel> model = store->PutModel(kDefaultNamespace, Model("breakfast", 3));
  ASSERT_TRUE(IsOk(model));
  EXPECT_EQ(model->version(), 3);
}

// A database file as a build with schema version 2 left it: migrations 1
// and 2, models with their counters, no environments or search sessions.
class SqliteV2Database : public SqliteV1Database {
 protected:
  void SetUp() override {
    SqliteV1Database::SetUp();
    ASSERT_EQ(sqlite::Migrations()[1].version, 2);
    RawSqlite raw(Path());
    raw.Exec(std::string(sqlite::Migrations()[1].sql));
    raw.Exec("INSERT INTO schema_version VALUES (2, '" +
             std::string(sqlite::Migrations()[1].description) + "', 2)");
  }
};

TEST_F(SqliteV2Database, UpgradeKeepsModelsAndCountersAndAddsEnvironmentsAndSearches) {
  const v1::SceneModel breakfast_1 = InsertModel("breakfast", 1, 1);
  const v1::SceneModel breakfast_2 = InsertModel("breakfast", 2, 2);
  RawSqlite(Path()).Exec("INSERT INTO model_names VALUES ('breakfast', 3)");  // 3 was deleted

  std::unique_ptr<ModelStore> store = Open();
  ASSERT_NE(store, nullptr);
  RawSqlite raw(Path());
  EXPECT_EQ(raw.QueryText("SELECT group_concat(version) FROM schema_version ORDER BY version"),
            EveryMigrationVersion());
  EXPECT_EQ(raw.QueryText("SELECT group_concat(applied_at_us) FROM schema_version"
                          " WHERE version < 3 ORDER BY version"),
            "1,2");  // the old versions did not run again

  for (const v1::SceneModel* model : {&breakfast_1, &breakfast_2}) {
    StatusOr<v1::SceneModel> got =
        store->GetModel(kDefaultNamespace, model->name(), model->version(), true);
    ASSERT_TRUE(IsOk(got));
    EXPECT_TRUE(ProtoEqual(*model, *got));
  }
  StatusOr<v1::SceneModel> breakfast_4 = store->PutModel(kDefaultNamespace, Model("breakfast", 4));
  ASSERT_TRUE(IsOk(breakfast_4));
  EXPECT_EQ(breakfast_4->version(), 4);  // the counter survived; 3 stays used up
  EXPECT_EQ(Counters(), "breakfast=4");

  // The new tables work from the first write on, numbering from one.
  StatusOr<v1::Environment> breakfast_env =
      store->PutEnvironment(kDefaultNamespace, Environment("breakfast", 1));
  ASSERT_TRUE(IsOk(breakfast_env));
  EXPECT_EQ(breakfast_env->version(), 1);
  EXPECT_TRUE(IsOk(store->GetEnvironment(kDefaultNamespace, "breakfast", 1, true)));
  StatusOr<v1::SearchSession> session = store->CreateSearch(kDefaultNamespace, Search(1));
  ASSERT_TRUE(IsOk(session));
  StatusOr<v1::SearchSession> session_again = store->GetSearch(kDefaultNamespace, session->id());
  ASSERT_TRUE(IsOk(session_again));
  EXPECT_TRUE(ProtoEqual(*session, *session_again));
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
  StatusOr<v1::SceneModel> model = store->PutModel(kDefaultNamespace, Model("breakfast", 1));
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_TRUE(HasCode(model, Code::kUnavailable));
  EXPECT_GE(waited, std::chrono::seconds(4));  // it waited instead of failing at once
  other.Exec("ROLLBACK");

  EXPECT_TRUE(IsOk(store->PutModel(kDefaultNamespace, Model("breakfast", 1))));  // and recovers
}

}  // namespace
}  // namespace sightline::storage::testing
