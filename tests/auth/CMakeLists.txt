add_executable(auth_tests access_policy_test.cc token_secret_test.cc)
target_link_libraries(auth_tests PRIVATE sightline_auth sightline_build_paths GTest::gtest GTest::gtest_main sightline_warnings)
target_include_directories(auth_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(auth_tests)
