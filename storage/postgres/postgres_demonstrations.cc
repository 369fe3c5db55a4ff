// PostgresModelStore: demonstrations. One row per upload, snapshots in one
// BYTEA, so an upload is visible entirely or not at all. The idempotency_key,
// unique in its namespace, decides races between replicas receiving the same
// retry.

#include <string>
#include <utility>
#include <vector>

#include "storage/page_token.h"
#include "storage/postgres/demonstration_rows.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/read_page.h"
#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

constexpr std::string_view kListing = "demonstrations";

// Selected by every query below, in this order; a query that needs
// `snapshots` or `seq` selects it next, as column kExtraColumn.
#define DEMONSTRATION_COLUMNS                                                           \
  "id, category, source, idempotency_key, object_types, snapshot_count, object_count, " \
  "sha256, created_at_us, namespace"
constexpr int kExtraColumn = 10;

// How often an upload looks again when the holder of its idempotency key is
// deleted between the conflicting INSERT and the read of that holder.
constexpr int kKeyAttempts = 3;

// The metadata of demonstration row `row`, without snapshots.
StatusOr<v1::Demonstration> ReadDemonstration(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      v1::Demonstration demo,
      DemonstrationWithObjectTypes(rows.Text(row, 9), rows.Text(row, 0), rows.Bytes(row, 4)));
  demo.set_category(rows.Text(row, 1));
  demo.set_source(rows.Text(row, 2));
  demo.set_idempotency_key(rows.Text(row, 3));  // NULL reads as ""
  demo.set_snapshot_count(static_cast<int32_t>(rows.Int(row, 5)));
  demo.set_object_count(static_cast<int32_t>(rows.Int(row, 6)));
  demo.set_sha256(rows.Text(row, 7));
  *demo.mutable_created_at() = MicrosToTimestamp(rows.Int(row, 8));
  return demo;
}

}  // namespace

StatusOr<v1::Demonstration> ReadDemonstrationWithSnapshots(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration demo, ReadDemonstration(rows, row));
  SIGHTLINE_RETURN_IF_ERROR(AttachSnapshots(demo, rows.Bytes(row, kExtraColumn)));
  return demo;
}

StatusOr<v1::Demonstration> PostgresModelStore::PutDemonstration(std::string_view space,
                                                                 const v1::Demonstration& demo) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  // Serializing and hashing are the expensive part: done before taking a
  // connection.
  SIGHTLINE_ASSIGN_OR_RETURN(DemonstrationToInsert prepared, PrepareDemonstration(demo));
  v1::Demonstration& stored = prepared.demo;
  stored.set_namespace_(std::string(space));

  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  const int64_t now = NowMicros();
  *stored.mutable_created_at() = MicrosToTimestamp(now);
  Params insert;
  insert.Text(stored.id()).Text(stored.category()).Text(stored.source());
  if (stored.idempotency_key().empty()) {
    insert.Null();  // NULLs do not collide under UNIQUE; "" would
  } else {
    insert.Text(stored.idempotency_key());
  }
  insert.Bytes(prepared.object_types)
      .Int(stored.snapshot_count())
      .Int(stored.object_count())
      .Text(stored.sha256())
      .Int(now)
      .Text(space)
      .Bytes(prepared.snapshots);
  // The key is claimed by the INSERT itself, not by a read before it: of
  // two replicas storing one key at once, one inserts and the other, after
  // waiting for it to commit, inserts nothing and reads the row that won
  // (READ COMMITTED: each statement sees what committed before it).
  for (int attempt = 0; attempt < kKeyAttempts; ++attempt) {
    SIGHTLINE_ASSIGN_OR_RETURN(
        const Result inserted,
        db->Exec("INSERT INTO demonstrations (" DEMONSTRATION_COLUMNS
                 ", snapshots) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11)"
                 " ON CONFLICT (namespace, idempotency_key) DO NOTHING",
                 insert));
    if (inserted.Affected() == 1) {
      SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
      return std::move(stored);
    }
    SIGHTLINE_ASSIGN_OR_RETURN(
        const Result existing,
        db->Exec("SELECT " DEMONSTRATION_COLUMNS
                 " FROM demonstrations WHERE namespace = $1 AND idempotency_key = $2",
                 Params().Text(space).Text(stored.idempotency_key())));
    if (existing.rows() == 1) {
      // Nothing was written: the transaction rolls back on return.
      SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration holder, ReadDemonstration(existing, 0));
      return RetriedDemonstration(std::move(holder), stored);
    }
    // The holder was deleted in between: the key is free again.
  }
  return Status(Code::kAborted, "idempotency_key '" + stored.idempotency_key() +
                                    "' is being stored and deleted concurrently; retry");
}

StatusOr<v1::Demonstration> PostgresModelStore::GetDemonstration(std::string_view space,
                                                                 std::string_view id,
                                                                 bool include_snapshots) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec(include_snapshots
                   ? "SELECT " DEMONSTRATION_COLUMNS
                     ", snapshots FROM demonstrations WHERE id = $1 AND namespace = $2"
                   : "SELECT " DEMONSTRATION_COLUMNS
                     " FROM demonstrations WHERE id = $1 AND namespace = $2",
               Params().Text(id).Text(space)));
  if (rows.rows() == 0) return DemonstrationNotFound(id);
  return include_snapshots ? ReadDemonstrationWithSnapshots(rows, 0) : ReadDemonstration(rows, 0);
}

StatusOr<Page<v1::Demonstration>> PostgresModelStore::ListDemonstrations(std::string_view space,
                                                                         std::string_view category,
                                                                         const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> after,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  Params params;
  params.Int(after.value_or(0)).Int(int64_t{size} + 1).Text(space);
  if (!category.empty()) params.Text(category);
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec(category.empty() ? "SELECT " DEMONSTRATION_COLUMNS
                                  ", seq FROM demonstrations WHERE seq > $1 AND namespace = $3"
                                  " ORDER BY seq LIMIT $2"
                                : "SELECT " DEMONSTRATION_COLUMNS
                                  ", seq FROM demonstrations WHERE seq > $1 AND namespace = $3"
                                  " AND category = $4 ORDER BY seq LIMIT $2",
               params));
  return ReadPage<v1::Demonstration>(rows, size, ReadDemonstration, [](const Result& r, int row) {
    return EncodePageToken(kListing, r.Int(row, kExtraColumn));
  });
}

Status PostgresModelStore::DeleteDemonstration(std::string_view space, std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(const Result deleted,
                             db->Exec("DELETE FROM demonstrations WHERE id = $1 AND namespace = $2",
                                      Params().Text(id).Text(space)));
  if (deleted.Affected() == 0) return DemonstrationNotFound(id);
  return txn.Commit();
}

StatusOr<std::vector<v1::Demonstration>> PostgresModelStore::LoadCategory(
    std::string_view space, std::string_view category) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT " DEMONSTRATION_COLUMNS
               ", snapshots FROM demonstrations WHERE namespace = $1 AND category = $2"
               " ORDER BY seq",
               Params().Text(space).Text(category)));
  std::vector<v1::Demonstration> demos;
  demos.reserve(static_cast<size_t>(rows.rows()));
  for (int row = 0; row < rows.rows(); ++row) {
    SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration demo, ReadDemonstrationWithSnapshots(rows, row));
    demos.push_back(std::move(demo));
  }
  return demos;
}

#undef DEMONSTRATION_COLUMNS

}  // namespace sightline::storage::postgres
