# End-to-end tests: the real sightlined binary on a free port with a fresh
# SQLite file per test (or a PostgreSQL database: the fleet tests), driven by the real `sightline` CLI and by gRPC stubs.
# No fakes: what these tests talk to is what we ship.

# Clients of the standard gRPC health and reflection services. Debian ships
# the servers inside libgrpc++ but no generated C++ clients, so the subsets
# the tests use are defined in proto/ (same packages and field numbers).
set(it_proto_dir ${CMAKE_CURRENT_SOURCE_DIR}/proto)
set(it_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${it_gen_dir})
set(it_gen_sources)
foreach(proto grpc/health/v1/health.proto grpc/reflection/v1alpha/reflection.proto)
  string(REGEX REPLACE "\\.proto$" "" base ${proto})
  set(outs ${it_gen_dir}/${base}.pb.cc ${it_gen_dir}/${base}.pb.h
           ${it_gen_dir}/${base}.grpc.pb.cc ${it_gen_dir}/${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
      --proto_path=${it_proto_dir}
      --cpp_out=${it_gen_dir}
      --grpc_out=${it_gen_dir}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${it_proto_dir}/${proto}
    DEPENDS ${it_proto_dir}/${proto}
    COMMENT "protoc ${proto} (integration tests)")
  list(APPEND it_gen_sources ${outs})
endforeach()
add_library(integration_grpc_std_proto STATIC ${it_gen_sources})
target_include_directories(integration_grpc_std_proto SYSTEM PUBLIC ${it_gen_dir})
target_link_libraries(integration_grpc_std_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

# The server fixture (server_process.cc, integration_fixture.cc), compiled
# once for every binary that starts sightlined: these tests, the soak and
# the simulator's end-to-end tests.
find_package(ZLIB REQUIRED)  # the hostile-client tests make gzip bodies

add_library(integration_fixture STATIC server_process.cc integration_fixture.cc)
target_include_directories(integration_fixture PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(integration_fixture
  PUBLIC sightline_proto sightline_formats gRPC::grpc++ protobuf::libprotobuf
         nlohmann_json::nlohmann_json Threads::Threads GTest::gtest sightline_build_paths
  PRIVATE sightline_warnings)
add_dependencies(integration_fixture sightlined)

add_executable(integration_tests
  tcp_relay.cc
  access_test.cc
  active_search_test.cc
  cli_end_to_end_test.cc
  crash_consistency_test.cc
  persistence_and_shutdown_test.cc
  upload_interruption_test.cc
  bad_input_test.cc
  fleet_test.cc
  hostile_client_test.cc
  learning_bounds_test.cc
  http_api_test.cc
  model_lifecycle_test.cc
  topology_selection_test.cc
  protocol_test.cc
  quotas_test.cc
  real_data_search_test.cc
  tls_test.cc)
target_link_libraries(integration_tests PRIVATE
  integration_fixture integration_grpc_std_proto sightline_requests sightline_forwarded_call
  sightline_auth PkgConfig::HTTPLIB ZLIB::ZLIB SQLite::SQLite3 sightline_test_support Eigen3::Eigen
  GTest::gtest_main sightline_warnings)
add_dependencies(integration_tests sightline)  # the CLI they run
# Each test starts its own server processes; run them one at a time so they
# do not fight over the cores (and over timing) with each other.
gtest_discover_tests(integration_tests
  DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS integration)

# The soak and the answers' memory in a binary of their own: their memory
# checks mean nothing under ASan, so scripts/test also builds and runs it
# optimized (label `optimized`), without the rest.
add_executable(soak_tests soak_test.cc answer_memory_test.cc)
target_link_libraries(soak_tests PRIVATE
  integration_fixture PkgConfig::HTTPLIB GTest::gtest_main sightline_warnings)
gtest_discover_tests(soak_tests
  DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 1800 RUN_SERIAL TRUE LABELS optimized)
