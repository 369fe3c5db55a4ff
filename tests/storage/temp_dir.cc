#include "temp_dir.h"

#include <stdlib.h>

#include <cstdio>
#include <string>
#include <system_error>

namespace sightline::storage::testing {

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "sightline-storage-XXXXXX");
  if (mkdtemp(pattern.data()) == nullptr) {
    std::perror("mkdtemp");
    std::abort();
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;  // best effort: a leftover temp dir fails nothing
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace sightline::storage::testing
