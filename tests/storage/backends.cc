#include "backends.h"

#include <iostream>
#include <mutex>

#include "assertions.h"
#include "raw_postgres.h"
#include "raw_sqlite.h"
#include "tests/support/postgres_server.h"

namespace sightline::storage::testing {
namespace {

std::string Quoted(std::string_view text) {
  std::string quoted = "'";
  for (char c : text) {
    quoted += c;
    if (c == '\'') quoted += c;
  }
  return quoted + "'";
}

Backend Sqlite() {
  return Backend{
      .name = "Sqlite",
      .fresh_url =
          [](const std::filesystem::path& dir) {
            return "sqlite://" + (dir / "store.db").string();
          },
      .corrupt_model =
          [](const std::string& url, std::string_view name, int64_t version) {
            RawSqlite(SqlitePath(url))
                .FlipByte("models", "bytes",
                          "name = " + Quoted(name) + " AND version = " + std::to_string(version));
          },
      .corrupt_snapshots =
          [](const std::string& url, std::string_view id) {
            RawSqlite(SqlitePath(url))
                .FlipByte("demonstrations", "snapshots", "id = " + Quoted(id));
          },
      .corrupt_environment =
          [](const std::string& url, std::string_view name, int64_t version) {
            RawSqlite(SqlitePath(url))
                .FlipByte("environments", "map",
                          "name = " + Quoted(name) + " AND version = " + std::to_string(version));
          },
      .query_text =
          [](const std::string& url, const std::string& sql) {
            return RawSqlite(SqlitePath(url)).QueryText(sql);
          },
  };
}

// One database per test on the shared server (the ctest fixture's, else this
// process's own); the corruptions flip what Sqlite() flips.
Backend Postgres() {
  return Backend{
      .name = "Postgres",
      .fresh_url =
          [](const std::filesystem::path&) {
            return ::sightline::testing::SharedPostgres()->CreateDatabase();
          },
      .corrupt_model =
          [](const std::string& url, std::string_view name, int64_t version) {
            RawPostgres(url).FlipByte("models", "bytes", "name = $1 AND version = $2",
                                      {std::string(name), std::to_string(version)});
          },
      .corrupt_snapshots =
          [](const std::string& url, std::string_view id) {
            RawPostgres(url).FlipByte("demonstrations", "snapshots", "id = $1", {std::string(id)});
          },
      .corrupt_environment =
          [](const std::string& url, std::string_view name, int64_t version) {
            RawPostgres(url).FlipByte("environments", "map", "name = $1 AND version = $2",
                                      {std::string(name), std::to_string(version)});
          },
      .query_text = [](const std::string& url,
                       const std::string& sql) { return RawPostgres(url).QueryText(sql); },
  };
}

}  // namespace

std::vector<Backend> AllBackends() {
  std::vector<Backend> backends = {Sqlite()};
  // Under CI=true a missing PostgreSQL fails the Postgres instances instead.
  std::string why;
  if (::sightline::testing::PostgresAvailable(&why) || ::sightline::testing::PostgresRequired()) {
    backends.push_back(Postgres());
  } else {
    static std::once_flag once;  // AllBackends() runs once per suite
    std::call_once(once, [&] {
      std::cerr << "storage tests: the PostgreSQL backend is skipped: " << why
                << " (install it with scripts/install-deps)\n";
    });
  }
  return backends;
}

void PrintTo(const Backend& backend, std::ostream* os) { *os << backend.name; }

std::string BackendName(const ::testing::TestParamInfo<Backend>& info) { return info.param.name; }

void StoreTest::SetUp() {
  url_ = GetParam().fresh_url(dir_.path());
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(url_);
  ASSERT_TRUE(IsOk(store)) << url_;
  store_ = std::move(*store);
}

std::unique_ptr<ModelStore> StoreTest::OpenAgain() {
  StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(url_);
  EXPECT_TRUE(IsOk(store)) << url_;
  return store.ok() ? std::move(*store) : nullptr;
}

}  // namespace sightline::storage::testing
