#pragma once
// Loading demonstration files into core values for tests and benchmarks,
// through the same parser and conversion the server uses.

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "convert/proto_conversion.h"
#include "core/scene_object.h"
#include "formats/demonstration_file.h"

namespace sightline::testing {

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct CategoryData {
  std::vector<core::Snapshot> snapshots;
  core::SymmetryTable symmetries;  // from the file's object_types
};

// Category name -> snapshots of every demonstration file given.
inline std::map<std::string, CategoryData> LoadCategories(const std::filesystem::path& file) {
  std::map<std::string, CategoryData> out;
  for (const auto& scene : formats::ParseDemonstrationJson(ReadFile(file))) {
    CategoryData& data = out[scene.header.category()];
    for (const auto& snapshot : scene.snapshots)
      data.snapshots.push_back(convert::ToCore(snapshot));
    convert::MergeSymmetries(scene.header.object_types(), data.symmetries);
  }
  return out;
}

// Symmetries of ../shared/data/env/object_database.json.
inline core::SymmetryTable LoadObjectDatabase(const std::filesystem::path& file) {
  core::SymmetryTable table;
  google::protobuf::RepeatedPtrField<v1::ObjectType> types;
  for (auto& type : formats::ParseObjectDatabaseJson(ReadFile(file))) *types.Add() = type;
  convert::MergeSymmetries(types, table);
  return table;
}

}  // namespace sightline::testing
