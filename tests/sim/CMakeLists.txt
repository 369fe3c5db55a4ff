# sightline-sim: unit tests of its offline parts (no server), and an
# end-to-end run against the real sightlined on the real lab data.
add_executable(sim_tests
  perception_test.cc
  world_test.cc
  robot_test.cc
  picture_test.cc
  episode_test.cc)
target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sim_tests PRIVATE sightline_sim sightline_build_paths GTest::gtest_main sightline_warnings)
gtest_discover_tests(sim_tests)

add_executable(sim_end_to_end_tests end_to_end_test.cc)
target_link_libraries(sim_end_to_end_tests PRIVATE
  sightline_sim integration_fixture GTest::gtest_main sightline_warnings)
add_dependencies(sim_end_to_end_tests sightlined sightline-sim)
gtest_discover_tests(sim_end_to_end_tests
  DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS integration)
