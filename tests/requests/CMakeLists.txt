add_executable(requests_tests json_reader_test.cc json_writer_test.cc)
target_link_libraries(requests_tests PRIVATE sightline_requests sightline_formats sightline_core GTest::gtest
                                             GTest::gtest_main sightline_build_paths
                                             sightline_warnings)
target_include_directories(requests_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(requests_tests)
