#pragma once
// The backends the ModelStore contract suites run against, and the fixture
// they share. A new backend (PostgreSQL) is one more entry in AllBackends().

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "storage/model_store.h"
#include "temp_dir.h"

namespace sightline::storage::testing {

struct Backend {
  std::string name;  // the test-name suffix
  // The URL of a new, empty store; file-based backends keep files in `dir`.
  std::function<std::string(const std::filesystem::path& dir)> fresh_url;
  // Damage behind the store's back, as a failing disk would: flip one byte
  // of the stored bytes of a model version / of a demonstration's snapshots
  // / of an environment version's map.
  std::function<void(const std::string& url, std::string_view name, int64_t version)> corrupt_model;
  std::function<void(const std::string& url, std::string_view demonstration_id)> corrupt_snapshots;
  std::function<void(const std::string& url, std::string_view name, int64_t version)>
      corrupt_environment;
  // The first column of the first row of `sql` as text ("" without rows or
  // for NULL), read behind the store's back: what an operator's SELECT sees.
  std::function<std::string(const std::string& url, const std::string& sql)> query_text;
};

std::vector<Backend> AllBackends();

// Lets gtest print a backend by name when a test fails.
void PrintTo(const Backend& backend, std::ostream* os);

// Names parameterized tests after their backend: "Demonstrations/Sqlite".
std::string BackendName(const ::testing::TestParamInfo<Backend>& info);

// A fresh store per test (its own directory, its own database).
class StoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override;
  // Another handle on the same database, as a second process would open it.
  std::unique_ptr<ModelStore> OpenAgain();

  TempDir dir_;
  std::string url_;
  std::unique_ptr<ModelStore> store_;
};

}  // namespace sightline::storage::testing
