// SqliteModelStore: environments (occupancy maps), versioned like models.
// Each version is one row: the map checksummed in full, and its header (the
// map without cells) beside it for reads that do not want the cells.

#include <string>
#include <utility>

#include "storage/page_token.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/read_page.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/sqlite/version_counter.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

constexpr std::string_view kListing = "environments";

// Selected by every query below, in this order; a query that needs the
// cells selects `map` next, as column kMapColumn.
#define ENVIRONMENT_COLUMNS "name, version, created_at_us, sha256, header, namespace"
constexpr int kMapColumn = 6;

// An environment row without its cells.
StatusOr<v1::Environment> ReadEnvironment(const Statement& row) {
  return EnvironmentWithoutCells(row.Text(5), row.Text(0), row.Int(1), row.Int(2), row.Text(3),
                                 row.Blob(4));
}

// An environment row with the whole map, checked against the stored sha256.
StatusOr<v1::Environment> ReadEnvironmentWithCells(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Environment environment, ReadEnvironment(row));
  SIGHTLINE_RETURN_IF_ERROR(AttachCells(environment, row.Blob(kMapColumn)));
  return environment;
}

}  // namespace

StatusOr<v1::Environment> SqliteModelStore::PutEnvironment(std::string_view space,
                                                           const v1::Environment& environment) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  // Serializing and hashing a large map are the expensive part: done before
  // the lock.
  SIGHTLINE_ASSIGN_OR_RETURN(EnvironmentToInsert prepared, PrepareEnvironment(environment));
  v1::Environment& stored = prepared.environment;
  stored.set_namespace_(std::string(space));

  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t version,
                             NextVersion(*db_, "environment_names", space, stored.name()));
  stored.set_version(version);
  const int64_t now = NowMicros();
  *stored.mutable_created_at() = MicrosToTimestamp(now);
  Statement insert = db_->Prepare("INSERT INTO environments (" ENVIRONMENT_COLUMNS
                                  ", map) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  insert.Bind(1, stored.name()).Bind(2, version).Bind(3, now).Bind(4, stored.sha256());
  insert.BindBlob(5, prepared.header).Bind(6, space).BindBlob(7, prepared.map);
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::move(stored);
}

StatusOr<v1::Environment> SqliteModelStore::GetEnvironment(std::string_view space,
                                                           std::string_view name, int64_t version,
                                                           bool include_cells) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  const std::string columns = include_cells ? ENVIRONMENT_COLUMNS ", map" : ENVIRONMENT_COLUMNS;
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare("SELECT " + columns + " FROM environments" +
                                 (version == 0 ? " WHERE namespace = ?3 AND name = ?1"
                                                 " ORDER BY version DESC LIMIT 1"
                                               : " WHERE namespace = ?3 AND name = ?1"
                                                 " AND version = ?2"));
  query.Bind(1, name).Bind(3, space);
  if (version != 0) query.Bind(2, version);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return EnvironmentNotFound(name, version);
  return include_cells ? ReadEnvironmentWithCells(query) : ReadEnvironment(query);
}

StatusOr<Page<v1::Environment>> SqliteModelStore::ListEnvironments(std::string_view space,
                                                                   const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<std::string> after,
                             DecodePageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  std::lock_guard lock(mu_);
  // The newest version of each name after the token's name; names are never
  // empty, so "" starts at the first.
  Statement query = db_->Prepare(
      "SELECT e.name, e.version, e.created_at_us, e.sha256, e.header, e.namespace"
      " FROM environments AS e"
      " JOIN (SELECT name, MAX(version) AS version FROM environments"
      "       WHERE namespace = ?3 AND name > ?1 GROUP BY name ORDER BY name LIMIT ?2) AS newest"
      " ON e.namespace = ?3 AND e.name = newest.name AND e.version = newest.version"
      " ORDER BY e.name");
  query.Bind(1, after.value_or("")).Bind(2, int64_t{size} + 1).Bind(3, space);
  return ReadPage<v1::Environment>(query, size, ReadEnvironment, [](const Statement& row) {
    return EncodePageToken(kListing, row.Text(0));
  });
}

StatusOr<int> SqliteModelStore::DeleteEnvironment(std::string_view space, std::string_view name,
                                                  int64_t version) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // environment_names is left alone: the numbers stay used up.
  Statement remove =
      db_->Prepare(version == 0 ? "DELETE FROM environments WHERE namespace = ?3 AND name = ?1"
                                : "DELETE FROM environments WHERE namespace = ?3 AND name = ?1"
                                  " AND version = ?2");
  remove.Bind(1, name).Bind(3, space);
  if (version != 0) remove.Bind(2, version);
  SIGHTLINE_RETURN_IF_ERROR(remove.Run());
  const int deleted = db_->Changes();
  if (deleted == 0) return EnvironmentNotFound(name, version);
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return deleted;
}

StatusOr<int> SqliteModelStore::PruneEnvironment(std::string_view space, std::string_view name,
                                                 int keep) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckKeep(keep));
  std::lock_guard lock(mu_);
  Statement remove = db_->Prepare(
      "DELETE FROM environments WHERE namespace = ?1 AND name = ?2"
      " AND version NOT IN (SELECT version FROM environments"
      "  WHERE namespace = ?1 AND name = ?2 ORDER BY version DESC LIMIT ?3)"
      " AND version NOT IN (SELECT environment_version FROM search_sessions"
      "  WHERE namespace = ?1 AND state = ?4 AND environment = ?2"
      "  AND environment_version IS NOT NULL)");
  remove.Bind(1, space).Bind(2, name).Bind(3, int64_t{keep}).Bind(4, int64_t{v1::SEARCH_ACTIVE});
  SIGHTLINE_RETURN_IF_ERROR(remove.Run());
  return db_->Changes();
}

#undef ENVIRONMENT_COLUMNS

}  // namespace sightline::storage::sqlite
