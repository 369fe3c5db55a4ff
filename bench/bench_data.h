#pragma once
// Finding the real data and learning models from it, for the bench programs.
//
// The lookup is the one of tests/support/real_data.h ($SIGHTLINE_DATA_DIR,
// else <repo>/../shared/data); that header is built on GoogleTest, which the
// bench programs do not link. A bench is not a test: without the data it says
// so loudly and exits 0 instead of failing.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "core/learner.h"
#include "core/scene_recognizer.h"
#include "tests/support/build_paths.h"
#include "tests/support/scene_data.h"

namespace sightline::bench {

inline std::filesystem::path DataSearchPath() {
  if (const char* dir = std::getenv("SIGHTLINE_DATA_DIR"); dir != nullptr && *dir != '\0')
    return dir;
  return (testing::SourceDir() / ".." / "shared" / "data").lexically_normal();
}

// The data directory, or nullopt after printing why nothing will run.
inline std::optional<std::filesystem::path> FindDataOrExplain(const char* program) {
  const std::filesystem::path dir = DataSearchPath();
  std::error_code error;
  if (std::filesystem::is_directory(dir / "demonstrations", error)) return dir;
  std::fprintf(
      stderr,
      "\n*** %s: real data not found at %s ***\n"
      "*** nothing was measured; set SIGHTLINE_DATA_DIR to the shared data directory ***\n\n",
      program, dir.string().c_str());
  return std::nullopt;
}

// One scene category of a demonstration file, with the symmetries it is
// learned with.
struct Category {
  std::string name;
  std::vector<core::Snapshot> snapshots;
  core::SymmetryTable symmetries;
};

// The categories of `file` (a name under demonstrations/), in file order of
// `names`. Symmetries are those of env/object_database.json overlaid by the
// file's own object types, as `sightline upload --object-db` does.
inline std::vector<Category> LoadCategories(const std::filesystem::path& data_dir,
                                            const std::string& file,
                                            const std::vector<std::string>& names) {
  const core::SymmetryTable database =
      testing::LoadObjectDatabase(data_dir / "env" / "object_database.json");
  auto loaded = testing::LoadCategories(data_dir / "demonstrations" / file);
  std::vector<Category> out;
  for (const std::string& name : names) {
    auto it = loaded.find(name);
    if (it == loaded.end()) throw std::runtime_error(file + " has no category " + name);
    Category category{name, std::move(it->second.snapshots), database};
    for (const auto& [type, symmetry] : it->second.symmetries) category.symmetries[type] = symmetry;
    out.push_back(std::move(category));
  }
  return out;
}

// Every category of every file under demonstrations/, by file name, then
// by category name.
inline std::vector<Category> LoadAllCategories(const std::filesystem::path& data_dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir / "demonstrations")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Category> out;
  for (const auto& file : files) {
    std::vector<std::string> names;
    for (const auto& [name, category] : testing::LoadCategories(file)) names.push_back(name);
    for (auto& c : LoadCategories(data_dir, file.filename().string(), names))
      out.push_back(std::move(c));
  }
  return out;
}

inline core::LearnOptions LearnOptionsFor(const Category& category,
                                          core::TopologyStrategy strategy) {
  core::LearnOptions options;
  options.strategy = strategy;
  options.symmetries = category.symmetries;
  return options;
}

// Learns `category` with `strategy`; a failure is a broken benchmark setup.
inline core::LearnResult LearnOrThrow(const Category& category, core::TopologyStrategy strategy) {
  core::LearnResult result =
      core::Learn(category.name, category.snapshots, LearnOptionsFor(category, strategy));
  if (!result.ok()) {
    throw std::runtime_error("learning " + category.name + " (" + core::ToString(strategy) +
                             ") failed: " + result.error().field + ": " + result.error().message);
  }
  return result;
}

inline double ThreadCpuUs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

// Median CPU time of recognizing each of the category's own snapshots (one
// instance asked for, as a robot asks), after one warm-up pass.
inline double OwnSnapshotsMedianUs(const Category& category,
                                   const core::SceneRecognizer& recognizer) {
  std::vector<double> times;
  for (int pass = 0; pass < 2; ++pass) {
    times.clear();
    for (const core::Snapshot& snapshot : category.snapshots) {
      const double start = ThreadCpuUs();
      const std::vector<core::SceneInstance> instances = recognizer.Recognize(snapshot.objects);
      times.push_back(ThreadCpuUs() - start);
    }
  }
  std::nth_element(times.begin(), times.begin() + static_cast<long>(times.size() / 2), times.end());
  return times.empty() ? 0.0 : times[times.size() / 2];
}

inline const std::vector<std::string>& Story1Categories() {
  static const std::vector<std::string> names = {"Gedeck_Ende", "gedeck", "Gedeck_Schrank_2",
                                                 "Spuelkorb_3"};
  return names;
}

}  // namespace sightline::bench
