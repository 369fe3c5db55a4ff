# What is done to a request without I/O, for the server, the CLI and the
# fuzz targets alike: validation (naming the field), the HTTP/JSON mapping,
# status names, and storage errors as gRPC statuses.
add_library(sightline_requests
  grpc_status.cc
  http_transcoder.cc
  json_reader.cc
  json_writer.cc
  search_validation.cc
  status_code_name.cc
  validation.cc)
target_include_directories(sightline_requests PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_requests
  PUBLIC sightline_proto gRPC::grpc++
  PRIVATE sightline_auth nlohmann_json::nlohmann_json sightline_warnings)
