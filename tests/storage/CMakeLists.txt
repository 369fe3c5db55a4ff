# The ModelStore contract, run against every backend in backends.cc, plus the
# SQLite backend's own specifics.
add_executable(storage_tests
  backends.cc
  demonstration_contract_test.cc
  environment_contract_test.cc
  job_contract_test.cc
  model_contract_test.cc
  page_token_test.cc
  persistence_contract_test.cc
  raw_sqlite.cc
  records_test.cc
  search_contract_test.cc
  sqlite_model_store_test.cc
  temp_dir.cc
  test_records.cc)
target_link_libraries(storage_tests PRIVATE
  sightline_storage SQLite::SQLite3 Threads::Threads
  GTest::gtest GTest::gmock GTest::gtest_main sightline_warnings)
gtest_discover_tests(storage_tests)
