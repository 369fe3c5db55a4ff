// SqliteModelStore: demonstrations. One row per upload, snapshots in one
// BLOB, so an upload is visible entirely or not at all.

#include <string>
#include <utility>
#include <vector>

#include "storage/page_token.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/demonstration_rows.h"
#include "storage/sqlite/read_page.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

constexpr std::string_view kListing = "demonstrations";

// Selected by every query below, in this order; a query that needs
// `snapshots` or `seq` selects it next, as column kExtraColumn.
#define DEMONSTRATION_COLUMNS                                                           \
  "id, category, source, idempotency_key, object_types, snapshot_count, object_count, " \
  "sha256, created_at_us, namespace"
constexpr int kExtraColumn = 10;

// The metadata of a demonstration row, without snapshots.
StatusOr<v1::Demonstration> ReadDemonstration(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration demo,
                             DemonstrationWithObjectTypes(row.Text(9), row.Text(0), row.Blob(4)));
  demo.set_category(row.Text(1));
  demo.set_source(row.Text(2));
  demo.set_idempotency_key(row.Text(3));  // NULL reads as ""
  demo.set_snapshot_count(static_cast<int32_t>(row.Int(5)));
  demo.set_object_count(static_cast<int32_t>(row.Int(6)));
  demo.set_sha256(row.Text(7));
  *demo.mutable_created_at() = MicrosToTimestamp(row.Int(8));
  return demo;
}

}  // namespace

StatusOr<v1::Demonstration> ReadDemonstrationWithSnapshots(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration demo, ReadDemonstration(row));
  SIGHTLINE_RETURN_IF_ERROR(AttachSnapshots(demo, row.Blob(kExtraColumn)));
  return demo;
}

StatusOr<v1::Demonstration> SqliteModelStore::PutDemonstration(std::string_view space,
                                                               const v1::Demonstration& demo) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  // Serializing and hashing are the expensive part: done before the lock.
  SIGHTLINE_ASSIGN_OR_RETURN(DemonstrationToInsert prepared, PrepareDemonstration(demo));
  v1::Demonstration& stored = prepared.demo;
  stored.set_namespace_(std::string(space));

  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  if (!demo.idempotency_key().empty()) {
    Statement query =
        db_->Prepare("SELECT " DEMONSTRATION_COLUMNS
                     " FROM demonstrations WHERE namespace = ?1 AND idempotency_key = ?2");
    query.Bind(1, space).Bind(2, demo.idempotency_key());
    SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
    if (found) {
      SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration existing, ReadDemonstration(query));
      return RetriedDemonstration(std::move(existing), stored);  // nothing to write
    }
  }

  const int64_t now = NowMicros();
  *stored.mutable_created_at() = MicrosToTimestamp(now);
  Statement insert =
      db_->Prepare("INSERT INTO demonstrations (" DEMONSTRATION_COLUMNS
                   ", snapshots) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  insert.Bind(1, stored.id()).Bind(2, stored.category()).Bind(3, stored.source());
  if (stored.idempotency_key().empty()) {
    insert.BindNull(4);  // NULLs do not collide under UNIQUE; "" would
  } else {
    insert.Bind(4, stored.idempotency_key());
  }
  insert.BindBlob(5, prepared.object_types)
      .Bind(6, int64_t{stored.snapshot_count()})
      .Bind(7, int64_t{stored.object_count()})
      .Bind(8, stored.sha256())
      .Bind(9, now)
      .Bind(10, space)
      .BindBlob(11, prepared.snapshots);
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::move(stored);
}

StatusOr<v1::Demonstration> SqliteModelStore::GetDemonstration(std::string_view space,
                                                               std::string_view id,
                                                               bool include_snapshots) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      include_snapshots ? "SELECT " DEMONSTRATION_COLUMNS
                          ", snapshots FROM demonstrations WHERE id = ?1 AND namespace = ?2"
                        : "SELECT " DEMONSTRATION_COLUMNS
                          " FROM demonstrations WHERE id = ?1 AND namespace = ?2");
  query.Bind(1, id).Bind(2, space);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return DemonstrationNotFound(id);
  return include_snapshots ? ReadDemonstrationWithSnapshots(query) : ReadDemonstration(query);
}

StatusOr<Page<v1::Demonstration>> SqliteModelStore::ListDemonstrations(std::string_view space,
                                                                       std::string_view category,
                                                                       const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> after,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      category.empty() ? "SELECT " DEMONSTRATION_COLUMNS
                         ", seq FROM demonstrations WHERE namespace = ?3 AND seq > ?1"
                         " ORDER BY seq LIMIT ?2"
                       : "SELECT " DEMONSTRATION_COLUMNS
                         ", seq FROM demonstrations WHERE namespace = ?3 AND category = ?4"
                         " AND seq > ?1 ORDER BY seq LIMIT ?2");
  query.Bind(1, after.value_or(0)).Bind(2, int64_t{size} + 1).Bind(3, space);
  if (!category.empty()) query.Bind(4, category);
  return ReadPage<v1::Demonstration>(query, size, ReadDemonstration, [](const Statement& row) {
    return EncodePageToken(kListing, row.Int(kExtraColumn));
  });
}

Status SqliteModelStore::DeleteDemonstration(std::string_view space, std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  Statement remove = db_->Prepare("DELETE FROM demonstrations WHERE id = ?1 AND namespace = ?2");
  remove.Bind(1, id).Bind(2, space);
  SIGHTLINE_RETURN_IF_ERROR(remove.Run());
  if (db_->Changes() == 0) return DemonstrationNotFound(id);
  return txn.Commit();
}

StatusOr<std::vector<v1::Demonstration>> SqliteModelStore::LoadCategory(std::string_view space,
                                                                        std::string_view category) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare("SELECT " DEMONSTRATION_COLUMNS
                                 ", snapshots FROM demonstrations WHERE namespace = ?1"
                                 " AND category = ?2 ORDER BY seq");
  query.Bind(1, space).Bind(2, category);
  std::vector<v1::Demonstration> demos;
  while (true) {
    SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration demo, ReadDemonstrationWithSnapshots(query));
    demos.push_back(std::move(demo));
  }
  return demos;
}

#undef DEMONSTRATION_COLUMNS

}  // namespace sightline::storage::sqlite
