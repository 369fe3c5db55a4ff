# Helpers the test areas share. Header-only ones (scene_data.h, ...) need no
# target; the compiled ones:
#   build_paths.h      the checkout and the built programs (sightline_build_paths,
#                      defined in build_paths.cmake: benchmarks use it too)
#   postgres_server.h  a throwaway PostgreSQL per test process, or the one of
#                      the whole ctest run (the `postgres` fixture below).
find_package(PostgreSQL REQUIRED)  # libpq (libpq-dev)

add_library(sightline_test_support STATIC postgres_server.cc)
target_include_directories(sightline_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_test_support
  PUBLIC PostgreSQL::PostgreSQL GTest::gtest
  PRIVATE Threads::Threads sightline_warnings)

# The CTest fixture `postgres`: one server for the whole run, so that each of
# the many one-test processes only creates a database (~50 ms) instead of
# starting a server (~1.3 s). Tests opt in with
#   PROPERTIES FIXTURES_REQUIRED postgres
#     ENVIRONMENT SIGHTLINE_TEST_POSTGRES_URL_FILE=${CMAKE_BINARY_DIR}/postgres-fixture/url
# and reach it through SharedPostgres(); without the fixture (the binary run
# by hand, or `ctest -FA postgres`) they start their own server.
add_executable(sightline_test_postgres postgres_fixture.cc)
target_link_libraries(sightline_test_postgres PRIVATE sightline_test_support sightline_warnings)
set(postgres_fixture_dir ${CMAKE_BINARY_DIR}/postgres-fixture)
add_test(NAME postgres_fixture_start
  COMMAND sightline_test_postgres start ${postgres_fixture_dir})
set_tests_properties(postgres_fixture_start PROPERTIES FIXTURES_SETUP postgres TIMEOUT 120)
add_test(NAME postgres_fixture_stop
  COMMAND sightline_test_postgres stop ${postgres_fixture_dir})
set_tests_properties(postgres_fixture_stop PROPERTIES FIXTURES_CLEANUP postgres TIMEOUT 60)

add_executable(postgres_server_tests postgres_server_test.cc)
target_link_libraries(postgres_server_tests PRIVATE
  sightline_test_support PostgreSQL::PostgreSQL GTest::gtest GTest::gtest_main sightline_warnings)
gtest_discover_tests(postgres_server_tests
  PROPERTIES FIXTURES_REQUIRED postgres TIMEOUT 120
    ENVIRONMENT SIGHTLINE_TEST_POSTGRES_URL_FILE=${postgres_fixture_dir}/url)
