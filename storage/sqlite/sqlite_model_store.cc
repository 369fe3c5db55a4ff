#include "storage/sqlite/sqlite_model_store.h"

#include <utility>

#include "storage/sqlite/connection.h"
#include "storage/sqlite/migrations.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {

StatusOr<std::unique_ptr<ModelStore>> SqliteModelStore::Open(const std::string& path) {
  SIGHTLINE_ASSIGN_OR_RETURN(std::unique_ptr<Connection> db, Connection::Open(path));
  SIGHTLINE_RETURN_IF_ERROR(Migrate(*db));
  return std::unique_ptr<ModelStore>(new SqliteModelStore(std::move(db)));
}

SqliteModelStore::SqliteModelStore(std::unique_ptr<Connection> db) : db_(std::move(db)) {}

SqliteModelStore::~SqliteModelStore() = default;

}  // namespace sightline::storage::sqlite
