#pragma once
// Where the real demonstration data lives, for tests that read it.
//
// Looks at $SIGHTLINE_DATA_DIR, else <repo>/../shared/data. Tests start with
//   SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
// which declares `const std::filesystem::path data_dir` or, if the data is
// missing, skips the test, except under CI=true, where it fails: CI must not
// pass by silently skipping. Skipping and failing return from the enclosing
// function, so use it in a TEST body (or another void function). The test
// target links sightline_build_paths.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string_view>
#include <system_error>

#include "tests/support/build_paths.h"

namespace sightline::testing {

// The directory that is searched, whether or not it exists.
inline std::filesystem::path RealDataSearchPath() {
  if (const char* dir = std::getenv("SIGHTLINE_DATA_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return (SourceDir() / ".." / "shared" / "data").lexically_normal();
}

inline std::optional<std::filesystem::path> RealDataDir() {
  const std::filesystem::path dir = RealDataSearchPath();
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error)) return std::nullopt;
  return dir;
}

inline bool RunningInCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

}  // namespace sightline::testing

#define SIGHTLINE_REQUIRE_REAL_DATA(dir_var)                                                \
  const std::optional<std::filesystem::path> dir_var##_found =                              \
      ::sightline::testing::RealDataDir();                                                  \
  if (!dir_var##_found) {                                                                   \
    if (::sightline::testing::RunningInCi()) {                                              \
      FAIL() << "real data missing at " << ::sightline::testing::RealDataSearchPath()       \
             << " (CI=true: real-data tests must run; set SIGHTLINE_DATA_DIR)";             \
    }                                                                                       \
    GTEST_SKIP() << "real data not found at " << ::sightline::testing::RealDataSearchPath() \
                 << "; set SIGHTLINE_DATA_DIR to run this test";                            \
  }                                                                                         \
  const std::filesystem::path dir_var = *dir_var##_found
