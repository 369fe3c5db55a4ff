# The ModelStore contract, run against every backend in backends.cc (SQLite,
# PostgreSQL), plus the SQLite backend's own specifics.
add_executable(storage_tests
  backends.cc
  demonstration_contract_test.cc
  environment_contract_test.cc
  export_contract_test.cc
  job_contract_test.cc
  model_contract_test.cc
  model_rules_test.cc
  page_token_test.cc
  persistence_contract_test.cc
  raw_postgres.cc
  raw_sqlite.cc
  records_test.cc
  namespace_contract_test.cc
  search_contract_test.cc
  sqlite_model_store_test.cc
  temp_dir.cc
  test_records.cc
  token_contract_test.cc)
target_link_libraries(storage_tests PRIVATE
  sightline_storage sightline_test_support SQLite::SQLite3 Threads::Threads
  GTest::gtest GTest::gmock GTest::gtest_main sightline_warnings)
# The Postgres instances share the server of the `postgres` fixture
# (tests/support/CMakeLists.txt), creating one database per test.
gtest_discover_tests(storage_tests
  PROPERTIES FIXTURES_REQUIRED postgres
    ENVIRONMENT SIGHTLINE_TEST_POSTGRES_URL_FILE=${CMAKE_BINARY_DIR}/postgres-fixture/url)
