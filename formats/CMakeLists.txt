# File formats: demonstration JSON, recognition query JSON, object database
# JSON, and the asr-ros SQLite recording importer (docs/formats.md).
add_library(sightline_formats
  json_node.cc
  value_json.cc
  demonstration_file.cc
  objects_file.cc
  object_database.cc
  occupancy_map_file.cc
  predicted_poses_file.cc
  sqlite_reader.cc
  asr_recording.cc)
target_include_directories(sightline_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_formats
  PUBLIC sightline_proto nlohmann_json::nlohmann_json SQLite::SQLite3
  PRIVATE sightline_warnings)
