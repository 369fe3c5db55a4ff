// PostgresModelStore: environments (occupancy maps), versioned like models.
// Each version is one row: the map checksummed in full, and its header (the
// map without cells) beside it, so reads that do not want the cells never
// fetch the map (stored out of line: it can be tens of megabytes).

#include <string>
#include <utility>

#include "storage/page_token.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/read_page.h"
#include "storage/postgres/version_counter.h"
#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

constexpr std::string_view kListing = "environments";

// Selected by every query below, in this order; a query that needs the
// cells selects `map` next, as column kMapColumn.
#define ENVIRONMENT_COLUMNS "name, version, created_at_us, sha256, header, namespace"
constexpr int kMapColumn = 6;

// Environment row `row` without its cells.
StatusOr<v1::Environment> ReadEnvironment(const Result& rows, int row) {
  return EnvironmentWithoutCells(rows.Text(row, 5), rows.Text(row, 0), rows.Int(row, 1),
                                 rows.Int(row, 2), rows.Text(row, 3), rows.Bytes(row, 4));
}

// Environment row `row` with the whole map, checked against the stored sha256.
StatusOr<v1::Environment> ReadEnvironmentWithCells(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Environment environment, ReadEnvironment(rows, row));
  SIGHTLINE_RETURN_IF_ERROR(AttachCells(environment, rows.Bytes(row, kMapColumn)));
  return environment;
}

}  // namespace

StatusOr<v1::Environment> PostgresModelStore::PutEnvironment(std::string_view space,
                                                             const v1::Environment& environment) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  // Serializing and hashing a large map are the expensive part: done before
  // taking a connection.
  SIGHTLINE_ASSIGN_OR_RETURN(EnvironmentToInsert prepared, PrepareEnvironment(environment));
  v1::Environment& stored = prepared.environment;
  stored.set_namespace_(std::string(space));

  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t version,
                             NextVersion(*db, "environment_names", space, stored.name()));
  stored.set_version(version);
  const int64_t now = NowMicros();
  *stored.mutable_created_at() = MicrosToTimestamp(now);
  SIGHTLINE_RETURN_IF_ERROR(db->Exec("INSERT INTO environments (" ENVIRONMENT_COLUMNS
                                     ", map) VALUES ($1, $2, $3, $4, $5, $6, $7)",
                                     Params()
                                         .Text(stored.name())
                                         .Int(version)
                                         .Int(now)
                                         .Text(stored.sha256())
                                         .Bytes(prepared.header)
                                         .Text(space)
                                         .Bytes(prepared.map))
                                .status());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::move(stored);
}

StatusOr<v1::Environment> PostgresModelStore::GetEnvironment(std::string_view space,
                                                             std::string_view name, int64_t version,
                                                             bool include_cells) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  const std::string columns = include_cells ? ENVIRONMENT_COLUMNS ", map" : ENVIRONMENT_COLUMNS;
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      version == 0
          ? db->Exec("SELECT " + columns +
                         " FROM environments WHERE namespace = $1 AND name = $2"
                         " ORDER BY version DESC LIMIT 1",
                     Params().Text(space).Text(name))
          : db->Exec("SELECT " + columns +
                         " FROM environments WHERE namespace = $1 AND name = $2 AND version = $3",
                     Params().Text(space).Text(name).Int(version)));
  if (rows.rows() == 0) return EnvironmentNotFound(name, version);
  return include_cells ? ReadEnvironmentWithCells(rows, 0) : ReadEnvironment(rows, 0);
}

StatusOr<Page<v1::Environment>> PostgresModelStore::ListEnvironments(std::string_view space,
                                                                     const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<std::string> after,
                             DecodePageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  // The newest version of each name after the token's name; names are never
  // empty, so "" starts at the first. Names collate as "C" (byte order, as
  // in SQLite), whatever the database's locale.
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT DISTINCT ON (name) " ENVIRONMENT_COLUMNS
               " FROM environments WHERE namespace = $1 AND name > $2"
               " ORDER BY name, version DESC LIMIT $3",
               Params().Text(space).Text(after.value_or("")).Int(int64_t{size} + 1)));
  return ReadPage<v1::Environment>(rows, size, ReadEnvironment, [](const Result& r, int row) {
    return EncodePageToken(kListing, r.Text(row, 0));
  });
}

StatusOr<int> PostgresModelStore::DeleteEnvironment(std::string_view space, std::string_view name,
                                                    int64_t version) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // environment_names is left alone: the numbers stay used up.
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result deleted,
      version == 0
          ? db->Exec("DELETE FROM environments WHERE namespace = $1 AND name = $2",
                     Params().Text(space).Text(name))
          : db->Exec("DELETE FROM environments WHERE namespace = $1 AND name = $2 AND version = $3",
                     Params().Text(space).Text(name).Int(version)));
  if (deleted.Affected() == 0) return EnvironmentNotFound(name, version);
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return deleted.Affected();
}

StatusOr<int> PostgresModelStore::PruneEnvironment(std::string_view space, std::string_view name,
                                                   int keep) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckKeep(keep));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result deleted,
      db->Exec("DELETE FROM environments WHERE namespace = $1 AND name = $2"
               " AND version NOT IN (SELECT version FROM environments"
               "  WHERE namespace = $1 AND name = $2 ORDER BY version DESC LIMIT $3)"
               " AND version NOT IN (SELECT environment_version FROM search_sessions"
               "  WHERE namespace = $1 AND state = $4 AND environment = $2"
               "  AND environment_version IS NOT NULL)",
               Params().Text(space).Text(name).Int(keep).Int(int64_t{v1::SEARCH_ACTIVE})));
  return deleted.Affected();
}

#undef ENVIRONMENT_COLUMNS

}  // namespace sightline::storage::postgres
