# ModelStore and its backends. SQL stays inside storage/sqlite/ and storage/postgres/.
add_library(sightline_storage
  job_rules.cc
  model_rules.cc
  open_model_store.cc
  page_token.cc
  postgres/connection.cc
  postgres/migrations.cc
  postgres/pool.cc
  postgres/postgres_export.cc
  postgres/postgres_demonstrations.cc
  postgres/postgres_environments.cc
  postgres/postgres_jobs.cc
  postgres/postgres_model_store.cc
  postgres/postgres_models.cc
  postgres/postgres_searches.cc
  postgres/postgres_tokens.cc
  postgres/version_counter.cc
  records.cc
  search_rules.cc
  store_check.cc
  store_records.cc
  token_rules.cc
  sqlite/connection.cc
  sqlite/error.cc
  sqlite/migrations.cc
  sqlite/sqlite_export.cc
  sqlite/sqlite_demonstrations.cc
  sqlite/sqlite_environments.cc
  sqlite/sqlite_jobs.cc
  sqlite/sqlite_model_store.cc
  sqlite/sqlite_models.cc
  sqlite/sqlite_searches.cc
  sqlite/sqlite_tokens.cc
  sqlite/statement.cc
  sqlite/version_counter.cc)
target_include_directories(sightline_storage PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sightline_storage
  PUBLIC sightline_proto
  PRIVATE SQLite::SQLite3 PostgreSQL::PostgreSQL OpenSSL::Crypto sightline_warnings)
