#pragma once
// The original's lab for next-best-view tests and benchmarks: its map, the
// object normals and the benchmark prediction clouds
// (../shared/data/benchmarks/peer_results_nbv.json describes them), read
// through the parsers and conversions the server uses.

#include <filesystem>
#include <vector>

#include "convert/occupancy_map_conversion.h"
#include "convert/search_conversion.h"
#include "core/next_best_view/occupancy_map.h"
#include "core/next_best_view/prediction_cloud.h"
#include "formats/occupancy_map_file.h"
#include "formats/predicted_poses_file.h"
#include "tests/support/scene_data.h"

namespace sightline::testing {

inline core::OccupancyMap LoadOccupancyMap(const std::filesystem::path& file) {
  return convert::ToCore(formats::ParseOccupancyMapJson(ReadFile(file)));
}

// Normals of ../shared/data/env/object_database.json.
inline core::NormalTable LoadNormals(const std::filesystem::path& file) {
  google::protobuf::RepeatedPtrField<v1::ObjectType> types;
  for (auto& type : formats::ParseObjectDatabaseJson(ReadFile(file))) *types.Add() = type;
  core::NormalTable table;
  convert::MergeNormals(types, table);
  return table;
}

inline std::vector<core::PredictedPose> LoadPredictedPoses(const std::filesystem::path& file) {
  std::vector<core::PredictedPose> poses;
  for (const v1::PredictedPose& pose : formats::ParsePredictedPosesJson(ReadFile(file)))
    poses.push_back(convert::ToCore(pose));
  return poses;
}

}  // namespace sightline::testing
