#include "raw_sqlite.h"

#include <gtest/gtest.h>

namespace sightline::storage::testing {
namespace {

// `sql` prepared, or a failed expectation (and a null statement).
sqlite3_stmt* Prepare(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK)
      << sql << ": " << sqlite3_errmsg(db);
  return stmt;
}

}  // namespace

RawSqlite::RawSqlite(const std::string& path) {
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK) << path;
  sqlite3_busy_timeout(db_, 5000);
}

RawSqlite::~RawSqlite() { sqlite3_close_v2(db_); }

void RawSqlite::Exec(const std::string& sql) {
  EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sql << ": " << sqlite3_errmsg(db_);
}

std::string RawSqlite::QueryText(const std::string& sql) {
  sqlite3_stmt* stmt = Prepare(db_, sql);
  std::string text;
  if (sqlite3_step(stmt) == SQLITE_ROW) {
    const unsigned char* value = sqlite3_column_text(stmt, 0);
    if (value != nullptr) text = reinterpret_cast<const char*>(value);
  }
  sqlite3_finalize(stmt);
  return text;
}

void RawSqlite::FlipByte(const std::string& table, const std::string& column,
                         const std::string& where) {
  sqlite3_stmt* read = Prepare(db_, "SELECT " + column + " FROM " + table + " WHERE " + where);
  ASSERT_EQ(sqlite3_step(read), SQLITE_ROW) << "no row in " << table << " where " << where;
  const auto* data = static_cast<const char*>(sqlite3_column_blob(read, 0));
  std::string bytes(data, static_cast<size_t>(sqlite3_column_bytes(read, 0)));
  sqlite3_finalize(read);
  ASSERT_FALSE(bytes.empty());
  bytes[bytes.size() / 2] = static_cast<char>(~bytes[bytes.size() / 2]);

  sqlite3_stmt* write = Prepare(db_, "UPDATE " + table + " SET " + column + " = ?1 WHERE " + where);
  sqlite3_bind_blob(write, 1, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  EXPECT_EQ(sqlite3_step(write), SQLITE_DONE) << sqlite3_errmsg(db_);
  EXPECT_EQ(sqlite3_changes(db_), 1);
  sqlite3_finalize(write);
}

std::string SqlitePath(const std::string& url) {
  constexpr std::string_view kScheme = "sqlite://";
  EXPECT_TRUE(url.starts_with(kScheme)) << url;
  return url.substr(kScheme.size());
}

}  // namespace sightline::storage::testing
