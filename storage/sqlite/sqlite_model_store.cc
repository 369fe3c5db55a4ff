#include "storage/sqlite/sqlite_model_store.h"

#include <filesystem>
#include <system_error>
#include <utility>

#include "storage/sqlite/connection.h"
#include "storage/sqlite/migrations.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {

StatusOr<std::unique_ptr<ModelStore>> SqliteModelStore::Open(const std::string& path) {
  // SQLite takes an empty file for a new database, but a store is never
  // empty (its first statement, turning on WAL, writes the header): an empty
  // file is one that lost its content, and starting afresh on it would hide
  // that.
  std::error_code error;
  if (std::filesystem::is_regular_file(path, error) &&
      std::filesystem::file_size(path, error) == 0 && !error) {
    return Status(Code::kFailedPrecondition,
                  "sqlite: " + path +
                      " is an empty file (0 bytes), not a Sightline store: restore it from a "
                      "backup, or remove it to start a new store");
  }
  SIGHTLINE_ASSIGN_OR_RETURN(std::unique_ptr<Connection> db, Connection::Open(path));
  SIGHTLINE_RETURN_IF_ERROR(Migrate(*db));
  return std::unique_ptr<ModelStore>(new SqliteModelStore(std::move(db)));
}

SqliteModelStore::SqliteModelStore(std::unique_ptr<Connection> db) : db_(std::move(db)) {}

SqliteModelStore::~SqliteModelStore() = default;

}  // namespace sightline::storage::sqlite
