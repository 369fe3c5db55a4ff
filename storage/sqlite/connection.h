#pragma once
// One SQLite connection configured the way every Sightline store needs it,
// and the write transaction that all changes go through.

#include <sqlite3.h>

#include <memory>
#include <string>
#include <string_view>

#include "storage/sqlite/statement.h"
#include "storage/status.h"

namespace sightline::storage::sqlite {

// Not thread-safe: the owner serializes access.
class Connection {
 public:
  // Opens (creating if needed) the database file at `path` with WAL
  // journaling, a 5 s busy timeout, foreign keys and full fsync on commit.
  // UNAVAILABLE if the file cannot be opened or created.
  static StatusOr<std::unique_ptr<Connection>> Open(const std::string& path);

  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  Statement Prepare(std::string_view sql) { return Statement(db_, sql); }

  // Runs SQL text of one or more statements that return no rows.
  Status Exec(const std::string& sql);

  // Rows changed by the latest INSERT, UPDATE or DELETE.
  int Changes() const { return sqlite3_changes(db_); }

  bool InTransaction() const { return sqlite3_get_autocommit(db_) == 0; }

 private:
  explicit Connection(sqlite3* db) : db_(db) {}

  sqlite3* db_;
};

// BEGIN IMMEDIATE on Begin(), rolled back on destruction unless Commit()
// succeeded. IMMEDIATE takes the write lock up front, so two writers never
// both read a state and then fail to upgrade to write it (no deadlock, and
// read-then-write logic such as bumping a version counter sees the latest commit).
class Transaction {
 public:
  explicit Transaction(Connection& db) : db_(db) {}
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  Status Begin();
  Status Commit();

 private:
  Connection& db_;
  bool open_ = false;
};

}  // namespace sightline::storage::sqlite
