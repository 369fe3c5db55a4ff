# sightlined: gRPC services around core/ and storage/.
add_library(sightline_server
  demonstration_service.cc
  environment_cache.cc
  environment_service.cc
  job_runner.cc
  logger.cc
  model_cache.cc
  model_service.cc
  next_view.cc
  pending_services.cc
  recognize_categories.cc
  recognition_service.cc
  rpc_log.cc
  search_service.cc
  search_validation.cc
  validation.cc)
target_include_directories(sightline_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_server
  PUBLIC sightline_core sightline_convert sightline_storage sightline_proto gRPC::grpc++ nlohmann_json::nlohmann_json
  PRIVATE sightline_warnings)

add_executable(sightlined server_main.cc)
target_link_libraries(sightlined PRIVATE
  sightline_server sightline_formats gRPC::grpc++_reflection CLI11::CLI11 Threads::Threads sightline_warnings)
install(TARGETS sightlined RUNTIME DESTINATION bin)
