add_executable(formats_tests
  demonstration_file_test.cc
  object_database_test.cc
  occupancy_map_file_test.cc
  asr_recording_test.cc
  real_data_test.cc)
target_link_libraries(formats_tests PRIVATE
  sightline_formats sightline_build_paths SQLite::SQLite3 GTest::gtest GTest::gmock GTest::gtest_main
  sightline_warnings)
gtest_discover_tests(formats_tests)
