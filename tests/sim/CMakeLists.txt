# sightline-sim: unit tests of its offline parts (no server), and an
# end-to-end run against the real sightlined on the real lab data.
add_executable(sim_tests
  perception_test.cc
  world_test.cc
  robot_test.cc
  picture_test.cc
  episode_test.cc)
target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_tests PRIVATE sightline_sim GTest::gtest_main sightline_warnings)
target_compile_definitions(sim_tests PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sim_tests)

# The integration tests' server fixture, built from their sources (not a
# copy) so the end-to-end test starts sightlined exactly as they do.
add_library(sim_server_fixture STATIC
  ../integration/server_process.cc
  ../integration/integration_fixture.cc)
target_include_directories(sim_server_fixture PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_server_fixture
  PUBLIC sightline_proto sightline_formats gRPC::grpc++ protobuf::libprotobuf
         nlohmann_json::nlohmann_json Threads::Threads GTest::gtest
  PRIVATE sightline_warnings)
target_compile_definitions(sim_server_fixture
  PRIVATE SIGHTLINE_SIGHTLINED="$<TARGET_FILE:sightlined>" SIGHTLINE_CLI="$<TARGET_FILE:sightline>"
  PUBLIC SIGHTLINE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

add_executable(sim_end_to_end_tests end_to_end_test.cc)
target_link_libraries(sim_end_to_end_tests PRIVATE
  sightline_sim sim_server_fixture GTest::gtest_main sightline_warnings)
target_compile_definitions(sim_end_to_end_tests PRIVATE
  SIGHTLINE_SIM="$<TARGET_FILE:sightline-sim>"
  SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sim_end_to_end_tests sightlined sightline-sim)
gtest_discover_tests(sim_end_to_end_tests
  DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS integration)
