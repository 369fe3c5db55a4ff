# The CLI's offline logic (no server needed) and the example data generator.
add_executable(clients_tests
  example_data_test.cc
  topology_arg_test.cc
  learn_arguments_test.cc
  dot_test.cc
  upload_test.cc
  print_test.cc
  session_test.cc
  cli_test.cc)
target_link_libraries(clients_tests PRIVATE sightline_cli sightline_formats sightline_build_paths GTest::gtest_main sightline_warnings)
add_dependencies(clients_tests sightline-make-examples)
gtest_discover_tests(clients_tests)
