add_executable(server_tests call_overrides_test.cc http_admission_test.cc http_chunks_test.cc
                            http_head_test.cc logger_test.cc planning_pool_test.cc
                            rate_limiter_test.cc sightlined_test.cc)
target_link_libraries(server_tests PRIVATE sightline_server GTest::gtest GTest::gtest_main
                                           sightline_warnings)
target_include_directories(server_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(server_tests)
