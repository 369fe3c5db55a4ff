// SqliteModelStore: versioned scene models, each version one checksummed row;
// model_names keeps the highest version ever assigned per name.

#include <limits>
#include <string>

#include "storage/page_token.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/read_page.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/sqlite/version_counter.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

constexpr std::string_view kNamesListing = "models";
constexpr std::string_view kVersionsListing = "model-versions";

// The columns ReadModel reads, in its order.
#define MODEL_COLUMNS "name, version, created_at_us, sha256, bytes, namespace"

// A row of (name, version, created_at_us, sha256, bytes, namespace), verified.
StatusOr<v1::SceneModel> ReadModel(const Statement& row, bool full) {
  return VerifyModel(row.Text(5), row.Text(0), row.Int(1), row.Int(2), row.Text(3), row.Blob(4),
                     full);
}

StatusOr<v1::SceneModel> ReadListedModel(const Statement& row) {
  return ListedModel(row.Text(5), row.Text(0), row.Int(1), row.Int(2), row.Text(3), row.Blob(4));
}

}  // namespace

StatusOr<v1::SceneModel> SqliteModelStore::InsertModelLocked(std::string_view space,
                                                             v1::SceneModel model) {
  SIGHTLINE_RETURN_IF_ERROR(CheckName("model.name", model.name()));
  // The number comes from the name's counter, not from the surviving rows.
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t version,
                             NextVersion(*db_, "model_names", space, model.name()));
  const int64_t now = NowMicros();
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, PrepareModel(model, space, version, now));
  Statement insert = db_->Prepare(
      "INSERT INTO models (namespace, name, version, created_at_us, sha256, bytes)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  insert.Bind(1, space).Bind(2, model.name()).Bind(3, version).Bind(4, now);
  insert.Bind(5, model.sha256()).BindBlob(6, bytes);
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  return model;
}

StatusOr<v1::SceneModel> SqliteModelStore::PutModel(std::string_view space,
                                                    const v1::SceneModel& model) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel stored, InsertModelLocked(space, model));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<v1::SceneModel> SqliteModelStore::GetModel(std::string_view space, std::string_view name,
                                                    int64_t version, bool full) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      version == 0 ? "SELECT " MODEL_COLUMNS
                     " FROM models"
                     " WHERE namespace = ?3 AND name = ?1 ORDER BY version DESC LIMIT 1"
                   : "SELECT " MODEL_COLUMNS
                     " FROM models"
                     " WHERE namespace = ?3 AND name = ?1 AND version = ?2");
  query.Bind(1, name).Bind(3, space);
  if (version != 0) query.Bind(2, version);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return ModelNotFound(name, version);
  return ReadModel(query, full);
}

StatusOr<Page<v1::SceneModel>> SqliteModelStore::ListModels(std::string_view space,
                                                            std::string_view name,
                                                            const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  const int size = EffectivePageSize(page);
  if (name.empty()) {
    SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<std::string> after,
                               DecodePageToken(kNamesListing, page.page_token));
    std::lock_guard lock(mu_);
    // The newest version of each name after the token's name; names are
    // never empty, so "" starts at the first.
    Statement query = db_->Prepare(
        "SELECT m.name, m.version, m.created_at_us, m.sha256, m.bytes, m.namespace"
        " FROM models AS m"
        " JOIN (SELECT name, MAX(version) AS version FROM models"
        "       WHERE namespace = ?3 AND name > ?1 GROUP BY name ORDER BY name LIMIT ?2) AS newest"
        " ON m.namespace = ?3 AND m.name = newest.name AND m.version = newest.version"
        " ORDER BY m.name");
    query.Bind(1, after.value_or("")).Bind(2, int64_t{size} + 1).Bind(3, space);
    return ReadPage<v1::SceneModel>(query, size, ReadListedModel, [](const Statement& row) {
      return EncodePageToken(kNamesListing, row.Text(0));
    });
  }
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> before,
                             DecodeIntPageToken(kVersionsListing, page.page_token));
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      "SELECT " MODEL_COLUMNS
      " FROM models"
      " WHERE namespace = ?4 AND name = ?1 AND version < ?2 ORDER BY version DESC LIMIT ?3");
  query.Bind(4, space)
      .Bind(1, name)
      .Bind(2, before.value_or(std::numeric_limits<int64_t>::max()))
      .Bind(3, int64_t{size} + 1);
  return ReadPage<v1::SceneModel>(query, size, ReadListedModel, [](const Statement& row) {
    return EncodePageToken(kVersionsListing, row.Int(1));
  });
}

StatusOr<int> SqliteModelStore::DeleteModel(std::string_view space, std::string_view name,
                                            int64_t version) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // model_names is left alone: the numbers stay used up.
  Statement remove =
      db_->Prepare(version == 0 ? "DELETE FROM models WHERE namespace = ?3 AND name = ?1"
                                : "DELETE FROM models WHERE namespace = ?3 AND name = ?1"
                                  " AND version = ?2");
  remove.Bind(1, name).Bind(3, space);
  if (version != 0) remove.Bind(2, version);
  SIGHTLINE_RETURN_IF_ERROR(remove.Run());
  const int deleted = db_->Changes();
  if (deleted == 0) return ModelNotFound(name, version);
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return deleted;
}

StatusOr<std::map<std::string, int64_t>> SqliteModelStore::LatestModelVersions(
    std::string_view space) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Statement query =
      db_->Prepare("SELECT name, MAX(version) FROM models WHERE namespace = ?1 GROUP BY name");
  query.Bind(1, space);
  std::map<std::string, int64_t> latest;
  while (true) {
    SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) break;
    latest.emplace(query.Text(0), query.Int(1));
  }
  return latest;
}

#undef MODEL_COLUMNS

}  // namespace sightline::storage::sqlite
