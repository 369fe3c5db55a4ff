#include "storage/sqlite/connection.h"

#include <utility>

#include "storage/sqlite/error.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

constexpr int kBusyTimeoutMs = 5000;

}  // namespace

StatusOr<std::unique_ptr<Connection>> Connection::Open(const std::string& path) {
  sqlite3* handle = nullptr;
  // NOMUTEX: the owner serializes access, so SQLite's own mutex is redundant.
  const int flags =
      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_EXRESCODE;
  const int rc = sqlite3_open_v2(path.c_str(), &handle, flags, nullptr);
  if (rc != SQLITE_OK) {
    Status status = SqliteError(rc, handle, "opening " + path);
    sqlite3_close_v2(handle);  // SQLite allocates a handle even on failure
    return status;
  }
  std::unique_ptr<Connection> db(new Connection(handle));
  sqlite3_extended_result_codes(handle, 1);
  sqlite3_busy_timeout(handle, kBusyTimeoutMs);

  // journal_mode answers with the mode it ended up in; a file system without
  // shared memory support silently stays in the old mode.
  Statement wal = db->Prepare("PRAGMA journal_mode = WAL");
  SIGHTLINE_ASSIGN_OR_RETURN(bool row, wal.Step());
  if (!row || wal.Text(0) != "wal") {
    return Status(Code::kUnavailable, "sqlite: " + path + ": cannot enable WAL journal mode");
  }
  // synchronous = FULL: an acknowledged write survives a power cut, not just
  // a process crash.
  SIGHTLINE_RETURN_IF_ERROR(db->Exec("PRAGMA foreign_keys = ON; PRAGMA synchronous = FULL;"));
  return db;
}

Connection::~Connection() { sqlite3_close_v2(db_); }

Status Connection::Exec(const std::string& sql) {
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) return SqliteError(rc, db_, "exec");
  return Status::Ok();
}

Transaction::~Transaction() {
  // Some errors (I/O, full disk) already rolled the transaction back.
  if (open_ && db_.InTransaction()) db_.Exec("ROLLBACK");
}

Status Transaction::Begin() {
  SIGHTLINE_RETURN_IF_ERROR(db_.Exec("BEGIN IMMEDIATE"));
  open_ = true;
  return Status::Ok();
}

Status Transaction::Commit() {
  SIGHTLINE_RETURN_IF_ERROR(db_.Exec("COMMIT"));
  open_ = false;
  return Status::Ok();
}

}  // namespace sightline::storage::sqlite
