#pragma once
// A prepared SQLite statement that finalizes itself.

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "storage/status.h"

namespace sightline::storage::sqlite {

// Errors from preparing and binding are kept and returned by the first
// Step() or Run(), so a caller checks once per statement. Parameter and
// column indexes are SQLite's: parameters from 1, columns from 0.
// Not thread-safe; it belongs to its connection's lock holder.
class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int index, int64_t value);
  Statement& BindDouble(int index, double value);
  Statement& Bind(int index, std::string_view text);
  Statement& BindBlob(int index, std::string_view bytes);
  Statement& BindNull(int index);

  // Advances to the next row: true if there is one to read, false when done.
  StatusOr<bool> Step();
  // Runs a statement that returns no rows to completion.
  Status Run();

  bool IsNull(int column) const;
  int64_t Int(int column) const;
  std::string Text(int column) const;
  std::string Blob(int column) const;

 private:
  void CheckBind(int rc, int index);

  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;  // the first preparing or binding error
};

}  // namespace sightline::storage::sqlite
