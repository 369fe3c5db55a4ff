// PostgresModelStore: versioned scene models, each version one checksummed
// row; model_names keeps the highest version ever assigned per name (in each
// namespace), and its row lock orders concurrent writers of one name.

#include <limits>
#include <string>

#include "storage/page_token.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/read_page.h"
#include "storage/postgres/version_counter.h"
#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

constexpr std::string_view kNamesListing = "models";
constexpr std::string_view kVersionsListing = "model-versions";
constexpr std::string_view kColumns = "name, version, created_at_us, sha256, bytes, namespace";

std::string Sql(std::string_view head, std::string_view tail) {
  return std::string(head) + std::string(kColumns) + std::string(tail);
}

// Row `row` of (name, version, created_at_us, sha256, bytes, namespace),
// verified.
StatusOr<v1::SceneModel> ReadModel(const Result& rows, int row, bool full) {
  return VerifyModel(rows.Text(row, 5), rows.Text(row, 0), rows.Int(row, 1), rows.Int(row, 2),
                     rows.Text(row, 3), rows.Bytes(row, 4), full);
}

StatusOr<v1::SceneModel> ReadListedModel(const Result& rows, int row) {
  return ListedModel(rows.Text(row, 5), rows.Text(row, 0), rows.Int(row, 1), rows.Int(row, 2),
                     rows.Text(row, 3), rows.Bytes(row, 4));
}

Status Notify(Connection& db, std::string_view name) {
  return db.Exec("SELECT pg_notify('sightline_models', $1)", Params().Text(name)).status();
}

}  // namespace

StatusOr<v1::SceneModel> PostgresModelStore::InsertModel(Connection& db, std::string_view space,
                                                         v1::SceneModel model) {
  SIGHTLINE_RETURN_IF_ERROR(CheckName("model.name", model.name()));
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t version,
                             NextVersion(db, "model_names", space, model.name()));
  const int64_t now = NowMicros();
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, PrepareModel(model, space, version, now));
  SIGHTLINE_RETURN_IF_ERROR(
      db.Exec("INSERT INTO models (namespace, name, version, created_at_us, sha256, bytes)"
              " VALUES ($1, $2, $3, $4, $5, $6)",
              Params()
                  .Text(space)
                  .Text(model.name())
                  .Int(version)
                  .Int(now)
                  .Text(model.sha256())
                  .Bytes(bytes))
          .status());
  SIGHTLINE_RETURN_IF_ERROR(Notify(db, model.name()));
  return model;
}

StatusOr<v1::SceneModel> PostgresModelStore::PutModel(std::string_view space,
                                                      const v1::SceneModel& model) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel stored, InsertModel(*db, space, model));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<v1::SceneModel> PostgresModelStore::GetModel(std::string_view space, std::string_view name,
                                                      int64_t version, bool full) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      version == 0
          ? db->Exec(Sql("SELECT ",
                         " FROM models WHERE namespace = $1 AND name = $2"
                         " ORDER BY version DESC LIMIT 1"),
                     Params().Text(space).Text(name))
          : db->Exec(
                Sql("SELECT ", " FROM models WHERE namespace = $1 AND name = $2 AND version = $3"),
                Params().Text(space).Text(name).Int(version)));
  if (rows.rows() == 0) return ModelNotFound(name, version);
  return ReadModel(rows, 0, full);
}

StatusOr<Page<v1::SceneModel>> PostgresModelStore::ListModels(std::string_view space,
                                                              std::string_view name,
                                                              const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  const int size = EffectivePageSize(page);
  if (name.empty()) {
    SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<std::string> after,
                               DecodePageToken(kNamesListing, page.page_token));
    SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
    // The newest version of each name after the token's name; names are
    // never empty, so "" starts at the first. Names collate as "C" (byte
    // order, as in SQLite), whatever the database's locale.
    SIGHTLINE_ASSIGN_OR_RETURN(
        const Result rows,
        db->Exec(Sql("SELECT DISTINCT ON (name) ",
                     " FROM models WHERE namespace = $1 AND name > $2"
                     " ORDER BY name, version DESC LIMIT $3"),
                 Params().Text(space).Text(after.value_or("")).Int(int64_t{size} + 1)));
    return ReadPage<v1::SceneModel>(rows, size, ReadListedModel, [](const Result& r, int row) {
      return EncodePageToken(kNamesListing, r.Text(row, 0));
    });
  }
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> before,
                             DecodeIntPageToken(kVersionsListing, page.page_token));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(const Result rows,
                             db->Exec(Sql("SELECT ",
                                          " FROM models WHERE namespace = $1 AND name = $2"
                                          " AND version < $3 ORDER BY version DESC LIMIT $4"),
                                      Params()
                                          .Text(space)
                                          .Text(name)
                                          .Int(before.value_or(std::numeric_limits<int64_t>::max()))
                                          .Int(int64_t{size} + 1)));
  return ReadPage<v1::SceneModel>(rows, size, ReadListedModel, [](const Result& r, int row) {
    return EncodePageToken(kVersionsListing, r.Int(row, 1));
  });
}

StatusOr<int> PostgresModelStore::DeleteModel(std::string_view space, std::string_view name,
                                              int64_t version) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_RETURN_IF_ERROR(CheckVersion(version));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // model_names is left alone: the numbers stay used up.
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result deleted,
      version == 0
          ? db->Exec("DELETE FROM models WHERE namespace = $1 AND name = $2",
                     Params().Text(space).Text(name))
          : db->Exec("DELETE FROM models WHERE namespace = $1 AND name = $2 AND version = $3",
                     Params().Text(space).Text(name).Int(version)));
  if (deleted.Affected() == 0) return ModelNotFound(name, version);
  SIGHTLINE_RETURN_IF_ERROR(Notify(*db, name));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return deleted.Affected();
}

StatusOr<std::map<std::string, int64_t>> PostgresModelStore::LatestModelVersions(
    std::string_view space) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT name, MAX(version) FROM models WHERE namespace = $1 GROUP BY name",
               Params().Text(space)));
  std::map<std::string, int64_t> latest;
  for (int row = 0; row < rows.rows(); ++row) latest.emplace(rows.Text(row, 0), rows.Int(row, 1));
  return latest;
}

}  // namespace sightline::storage::postgres
