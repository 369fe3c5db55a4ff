#include "backends.h"

#include "assertions.h"
#include "raw_sqlite.h"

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
  };
}

}  // namespace

std::vector<Backend> AllBackends() { return {Sqlite()}; }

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
