#pragma once
// Direct access to a SQLite store's file, behind the store's back: to check
// what the backend wrote and to damage it on purpose. Failures fail the
// current test.

#include <sqlite3.h>

#include <string>

namespace sightline::storage::testing {

class RawSqlite {
 public:
  explicit RawSqlite(const std::string& path);
  ~RawSqlite();
  RawSqlite(const RawSqlite&) = delete;
  RawSqlite& operator=(const RawSqlite&) = delete;

  void Exec(const std::string& sql);
  // The first column of the first row of `sql` as text; "" without rows.
  std::string QueryText(const std::string& sql);
  // Inverts one byte in the middle of the BLOB `column` of the one row of
  // `table` matching `where`, as a failing disk might.
  void FlipByte(const std::string& table, const std::string& column, const std::string& where);

 private:
  sqlite3* db_ = nullptr;
};

// The file path of a sqlite:// store URL.
std::string SqlitePath(const std::string& url);

}  // namespace sightline::storage::testing
