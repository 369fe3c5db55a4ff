#pragma once
// A minimal read-only SQLite access layer for importers: RAII handles, and
// every SQLite failure turned into a FormatError that names the file.

#include <sqlite3.h>

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <utility>

namespace sightline::formats::internal {

class SqliteStatement {
 public:
  // Advances to the next row; false when there is none.
  bool Step();
  bool IsNull(int column) const;
  bool IsNumber(int column) const;  // INTEGER or REAL storage class
  std::int64_t Int(int column) const;
  double Double(int column) const;
  std::string Text(int column) const;  // NULL reads as ""

 private:
  friend class SqliteReader;
  struct Finalizer {
    void operator()(sqlite3_stmt* statement) const { sqlite3_finalize(statement); }
  };
  SqliteStatement(sqlite3_stmt* statement, std::string file)
      : statement_(statement), file_(std::move(file)) {}

  std::unique_ptr<sqlite3_stmt, Finalizer> statement_;
  std::string file_;
};

class SqliteReader {
 public:
  // Opens without write access, so importing can never modify a recording.
  explicit SqliteReader(const std::string& path);

  std::set<std::string> TableNames();
  std::set<std::string> ColumnNames(std::string_view table);
  SqliteStatement Prepare(std::string_view sql);

 private:
  struct Closer {
    void operator()(sqlite3* db) const { sqlite3_close(db); }
  };
  [[noreturn]] void Fail(int code) const;

  std::string path_;
  std::unique_ptr<sqlite3, Closer> db_;
};

}  // namespace sightline::formats::internal
