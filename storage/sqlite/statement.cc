#include "storage/sqlite/statement.h"

#include <string>

#include "storage/sqlite/error.h"

namespace sightline::storage::sqlite {

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
  // Preparing fails only on a programming error (or a broken file): name the
  // SQL so the test that hits it says which.
  if (rc != SQLITE_OK) status_ = SqliteError(rc, db_, "prepare `" + std::string(sql) + "`");
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

void Statement::CheckBind(int rc, int index) {
  if (rc != SQLITE_OK) status_ = SqliteError(rc, db_, "bind ?" + std::to_string(index));
}

Statement& Statement::Bind(int index, int64_t value) {
  if (status_.ok()) CheckBind(sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::BindDouble(int index, double value) {
  if (status_.ok()) CheckBind(sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::Bind(int index, std::string_view text) {
  if (status_.ok()) {
    CheckBind(
        sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
        index);
  }
  return *this;
}

Statement& Statement::BindBlob(int index, std::string_view bytes) {
  if (!status_.ok()) return *this;
  // A null data pointer would bind NULL, but an empty message is a valid,
  // empty BLOB.
  if (bytes.empty()) {
    CheckBind(sqlite3_bind_zeroblob(stmt_, index, 0), index);
  } else {
    CheckBind(sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT),
              index);
  }
  return *this;
}

Statement& Statement::BindNull(int index) {
  if (status_.ok()) CheckBind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

StatusOr<bool> Statement::Step() {
  if (!status_.ok()) return status_;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  // Step errors are about the database (busy, I/O, constraints), not the
  // SQL text, which would only leak backend detail into API messages.
  return SqliteError(rc, db_, "step");
}

Status Statement::Run() {
  StatusOr<bool> row = Step();
  while (row.ok() && *row) row = Step();
  return row.status();
}

bool Statement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

int64_t Statement::Int(int column) const { return sqlite3_column_int64(stmt_, column); }

std::string Statement::Text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::string Statement::Blob(int column) const {
  // SQLite's order: the pointer first, then the size it converted to.
  const void* bytes = sqlite3_column_blob(stmt_, column);
  if (bytes == nullptr) return {};
  return std::string(static_cast<const char*>(bytes),
                     static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
}

}  // namespace sightline::storage::sqlite
