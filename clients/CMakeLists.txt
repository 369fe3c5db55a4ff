# Channel credentials from --ca-file/--cert/--key/--tls: the CLI, the
# simulator and bench/grpc_load all take them from here.
add_library(sightline_channel STATIC channel_credentials.cc)
target_include_directories(sightline_channel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_channel PUBLIC gRPC::grpc++ CLI11::CLI11 PRIVATE sightline_warnings)

# The `sightline` CLI (docs/cli.md). Everything but main() is a library so
# clients_tests can test it without a server.
add_library(sightline_cli STATIC
  sightline/admin_commands.cc
  sightline/demonstration_listing.cc
  sightline/run.cc
  sightline/session.cc
  sightline/token_commands.cc
  sightline/topology_arg.cc
  sightline/learn_arguments.cc
  sightline/noise_arguments.cc
  sightline/dot.cc
  sightline/print.cc
  sightline/progress.cc
  sightline/upload_command.cc
  sightline/demo_commands.cc
  sightline/model_commands.cc
  sightline/recognize_command.cc
  sightline/search_commands.cc)
target_include_directories(sightline_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_cli
  PUBLIC sightline_channel sightline_requests sightline_auth sightline_proto sightline_formats sightline_storage gRPC::grpc++ protobuf::libprotobuf CLI11::CLI11
         OpenSSL::Crypto Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE sightline_warnings)

add_executable(sightline sightline/main.cc)
target_link_libraries(sightline PRIVATE sightline_cli sightline_warnings)
install(TARGETS sightline RUNTIME DESTINATION bin)

add_subdirectory(sim)
