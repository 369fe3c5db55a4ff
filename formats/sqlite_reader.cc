#include "formats/sqlite_reader.h"

#include <utility>

#include "formats/demonstration_file.h"

namespace sightline::formats::internal {

bool SqliteStatement::Step() {
  const int code = sqlite3_step(statement_.get());
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) return false;
  throw FormatError(file_ +
                    ": cannot read: " + sqlite3_errmsg(sqlite3_db_handle(statement_.get())));
}

bool SqliteStatement::IsNull(int column) const {
  return sqlite3_column_type(statement_.get(), column) == SQLITE_NULL;
}

bool SqliteStatement::IsNumber(int column) const {
  const int type = sqlite3_column_type(statement_.get(), column);
  return type == SQLITE_INTEGER || type == SQLITE_FLOAT;
}

std::int64_t SqliteStatement::Int(int column) const {
  return sqlite3_column_int64(statement_.get(), column);
}

double SqliteStatement::Double(int column) const {
  return sqlite3_column_double(statement_.get(), column);
}

std::string SqliteStatement::Text(int column) const {
  const unsigned char* text = sqlite3_column_text(statement_.get(), column);
  if (text == nullptr) return "";
  // Text may contain NUL bytes; take the byte count SQLite reports.
  const int size = sqlite3_column_bytes(statement_.get(), column);
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(size));
}

SqliteReader::SqliteReader(const std::string& path) : path_(path) {
  sqlite3* db = nullptr;
  const int code = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  db_.reset(db);  // sqlite3_open_v2 returns a handle even on failure; it must be closed
  if (code != SQLITE_OK) throw FormatError(path_ + ": cannot open: " + sqlite3_errmsg(db));
  sqlite3_extended_result_codes(db, 1);
}

std::set<std::string> SqliteReader::TableNames() {
  SqliteStatement statement = Prepare("SELECT name FROM sqlite_master WHERE type = 'table'");
  std::set<std::string> names;
  while (statement.Step()) names.insert(statement.Text(0));
  return names;
}

std::set<std::string> SqliteReader::ColumnNames(std::string_view table) {
  // PRAGMA arguments cannot be bound; the table names come from our own code.
  SqliteStatement statement = Prepare("PRAGMA table_info(\"" + std::string(table) + "\")");
  std::set<std::string> names;
  while (statement.Step()) names.insert(statement.Text(1));
  return names;
}

SqliteStatement SqliteReader::Prepare(std::string_view sql) {
  sqlite3_stmt* statement = nullptr;
  const int code =
      sqlite3_prepare_v2(db_.get(), sql.data(), static_cast<int>(sql.size()), &statement, nullptr);
  if (code != SQLITE_OK) {
    sqlite3_finalize(statement);
    Fail(code);
  }
  return SqliteStatement(statement, path_);
}

void SqliteReader::Fail(int code) const {
  const std::string reason = sqlite3_errmsg(db_.get());
  // SQLite opens lazily: a file that is not a database only shows on first use.
  if ((code & 0xff) == SQLITE_NOTADB) throw FormatError(path_ + ": not an SQLite database");
  throw FormatError(path_ + ": cannot read: " + reason);
}

}  // namespace sightline::formats::internal
