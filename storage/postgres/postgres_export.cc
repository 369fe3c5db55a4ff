// PostgresModelStore: the whole store as records (sightline admin
// export|import). An export reads one REPEATABLE READ snapshot through
// server-side cursors, so a store of many gigabytes is streamed a few rows
// at a time; an import is one transaction that locks every table against
// writers, refuses a store that holds anything and keeps every id, version,
// counter, revision, timestamp and namespace of the records.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "storage/job_rules.h"
#include "storage/postgres/demonstration_rows.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/token_rows.h"
#include "storage/records.h"
#include "storage/search_rules.h"
#include "storage/status_macros.h"
#include "storage/store_records.h"
#include "storage/token_rules.h"

namespace sightline::storage::postgres {
namespace {

// Rows one FETCH brings over: a bound on the memory of an export, whatever
// the size of the store (an environment map alone can be 25 MB).
constexpr int kFetchRows = 8;

// Calls `each(rows, row)` for every row of `select`, in its order, fetched
// kFetchRows at a time; stops at the first error. Inside a transaction.
template <typename EachRow>
Status ForEachRow(Connection& db, std::string_view select, EachRow each) {
  SIGHTLINE_RETURN_IF_ERROR(
      db.ExecScript("DECLARE export_rows NO SCROLL CURSOR FOR " + std::string(select)));
  const std::string fetch = "FETCH " + std::to_string(kFetchRows) + " FROM export_rows";
  for (;;) {
    SIGHTLINE_ASSIGN_OR_RETURN(const Result rows, db.Exec(fetch));
    for (int row = 0; row < rows.rows(); ++row) {
      SIGHTLINE_RETURN_IF_ERROR(each(rows, row));
    }
    if (rows.rows() < kFetchRows) break;
  }
  return db.ExecScript("CLOSE export_rows");
}

// Row `row` of (id, job, namespace, worker, lease_until_us, updated_at_us);
// the job's namespace is the column's, as GetJob reads it.
StatusOr<v1::JobRecord> ReadJobRecord(const Result& rows, int row) {
  v1::JobRecord record;
  SIGHTLINE_ASSIGN_OR_RETURN(*record.mutable_job(),
                             ParseJob(rows.Text(row, 0), rows.Bytes(row, 1)));
  record.mutable_job()->set_namespace_(rows.Text(row, 2));
  record.set_worker(rows.Text(row, 3));             // NULL reads as ""
  record.set_lease_until_micros(rows.Int(row, 4));  // NULL reads as 0
  record.set_updated_at_micros(rows.Int(row, 5));
  return record;
}

// Row `row` of (name, version, created_at_us, sha256, header, namespace,
// map): the environment as GetEnvironment(namespace, name, version, true)
// returns it, verified.
StatusOr<v1::Environment> ReadEnvironment(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      v1::Environment environment,
      EnvironmentWithoutCells(rows.Text(row, 5), rows.Text(row, 0), rows.Int(row, 1),
                              rows.Int(row, 2), rows.Text(row, 3), rows.Bytes(row, 4)));
  SIGHTLINE_RETURN_IF_ERROR(AttachCells(environment, rows.Bytes(row, 6)));
  return environment;
}

// Row `row` of (id, body, namespace): the session as GetSearch returns it.
StatusOr<v1::SearchSession> ReadSearch(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession session,
                             ParseSearch(rows.Text(row, 0), rows.Bytes(row, 1)));
  session.set_namespace_(rows.Text(row, 2));
  return session;
}

// Row `row` of (name, last_version, namespace).
v1::VersionCounter ReadCounter(const Result& rows, int row) {
  v1::VersionCounter counter;
  counter.set_name(rows.Text(row, 0));
  counter.set_last_version(rows.Int(row, 1));
  counter.set_namespace_(rows.Text(row, 2));
  return counter;
}

// Raises `counter_table`'s number for `name` in namespace `space` to at
// least `version`.
Status RaiseCounter(Connection& db, std::string_view counter_table, std::string_view space,
                    std::string_view name, int64_t version) {
  return db
      .Exec("INSERT INTO " + std::string(counter_table) +
                " AS c (namespace, name, last_version) VALUES ($1, $2, $3)"
                " ON CONFLICT (namespace, name) DO UPDATE"
                " SET last_version = GREATEST(c.last_version, EXCLUDED.last_version)",
            Params().Text(space).Text(name).Int(version))
      .status();
}

// Inside the import's transaction: the rows of one record, checked by
// CheckImportRecord, with the columns and bytes its Put method would write,
// in the namespace ImportedNamespace gives it.
Status InsertRecord(Connection& db, const v1::StoreRecord& record) {
  switch (record.record_case()) {
    case v1::StoreRecord::kDemonstration: {
      const v1::Demonstration& demo = record.demonstration();
      SIGHTLINE_ASSIGN_OR_RETURN(const DemonstrationBlobs blobs, DemonstrationBlobsOf(demo));
      Params params;
      params.Text(ImportedNamespace(demo.namespace_()))
          .Text(demo.id())
          .Text(demo.category())
          .Text(demo.source());
      if (demo.idempotency_key().empty()) {
        params.Null();  // as PutDemonstration: NULLs do not collide under UNIQUE
      } else {
        params.Text(demo.idempotency_key());
      }
      params.Bytes(blobs.object_types)
          .Int(demo.snapshot_count())
          .Int(demo.object_count())
          .Text(demo.sha256())
          .Int(TimestampToMicros(demo.created_at()))
          .Bytes(blobs.snapshots);
      return db
          .Exec(
              "INSERT INTO demonstrations (namespace, id, category, source, idempotency_key,"
              " object_types, snapshot_count, object_count, sha256, created_at_us, snapshots)"
              " VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11)",
              params)
          .status();
    }
    case v1::StoreRecord::kModel: {
      const v1::SceneModel& model = record.model();
      const std::string space = ImportedNamespace(model.namespace_());
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, ModelChecksumBytes(model));
      SIGHTLINE_RETURN_IF_ERROR(
          db.Exec("INSERT INTO models (namespace, name, version, created_at_us, sha256, bytes)"
                  " VALUES ($1, $2, $3, $4, $5, $6)",
                  Params()
                      .Text(space)
                      .Text(model.name())
                      .Int(model.version())
                      .Int(TimestampToMicros(model.created_at()))
                      .Text(model.sha256())
                      .Bytes(bytes))
              .status());
      return RaiseCounter(db, "model_names", space, model.name(), model.version());
    }
    case v1::StoreRecord::kModelCounter: {
      const v1::VersionCounter& counter = record.model_counter();
      return RaiseCounter(db, "model_names", ImportedNamespace(counter.namespace_()),
                          counter.name(), counter.last_version());
    }
    case v1::StoreRecord::kJob: {
      const v1::JobRecord& job_record = record.job();
      v1::Job job = job_record.job();
      job.set_namespace_(ImportedNamespace(job.namespace_()));  // in its bytes too, as CreateJob
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(job));
      Params params;
      params.Text(job.id()).Text(job.namespace_()).Text(job.category()).Int(int64_t{job.state()});
      if (job_record.worker().empty()) {
        params.Null().Null();  // held by nobody, as the job writers leave it
      } else {
        params.Text(job_record.worker()).Int(job_record.lease_until_micros());
      }
      params.Bytes(bytes)
          .Int(TimestampToMicros(job.created_at()))
          .Int(job_record.updated_at_micros());
      return db
          .Exec(
              "INSERT INTO jobs (id, namespace, category, state, worker, lease_until_us, job,"
              " created_at_us, updated_at_us) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
              params)
          .status();
    }
    case v1::StoreRecord::kEnvironment: {
      const v1::Environment& environment = record.environment();
      const std::string space = ImportedNamespace(environment.namespace_());
      SIGHTLINE_ASSIGN_OR_RETURN(const EnvironmentBlobs blobs, EnvironmentBlobsOf(environment));
      SIGHTLINE_RETURN_IF_ERROR(
          db.Exec("INSERT INTO environments (namespace, name, version, created_at_us, sha256,"
                  " header, map) VALUES ($1, $2, $3, $4, $5, $6, $7)",
                  Params()
                      .Text(space)
                      .Text(environment.name())
                      .Int(environment.version())
                      .Int(TimestampToMicros(environment.created_at()))
                      .Text(environment.sha256())
                      .Bytes(blobs.header)
                      .Bytes(blobs.map))
              .status());
      return RaiseCounter(db, "environment_names", space, environment.name(),
                          environment.version());
    }
    case v1::StoreRecord::kEnvironmentCounter: {
      const v1::VersionCounter& counter = record.environment_counter();
      return RaiseCounter(db, "environment_names", ImportedNamespace(counter.namespace_()),
                          counter.name(), counter.last_version());
    }
    case v1::StoreRecord::kSearch: {
      v1::SearchSession session = record.search();
      session.set_namespace_(ImportedNamespace(session.namespace_()));  // in its body too
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, SearchBodyOf(session));
      return db
          .Exec(
              "INSERT INTO search_sessions (id, namespace, revision, state, created_at_us,"
              " updated_at_us, body, environment, environment_version)"
              " VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
              Params()
                  .Text(session.id())
                  .Text(session.namespace_())
                  .Int(session.revision())
                  .Int(int64_t{session.state()})
                  .Int(TimestampToMicros(session.created_at()))
                  .Int(TimestampToMicros(session.updated_at()))
                  .Bytes(body)
                  .Text(session.environment())
                  .Int(session.environment_version()))
          .status();
    }
    case v1::StoreRecord::kToken:
      return InsertTokenRow(db, record.token());
    case v1::StoreRecord::kHeader:
    case v1::StoreRecord::kTrailer:
    case v1::StoreRecord::RECORD_NOT_SET:
      break;
  }
  // CheckImportRecord refuses these before they get here.
  return Status(Code::kInvalidArgument, "not a data record");
}

}  // namespace

Status PostgresModelStore::CheckIntegrity() {
  // Nothing below the records to check without extensions (amcheck): the
  // server keeps its pages consistent. Whether it answers is still news.
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  return db->ExecScript("SELECT 1");
}

Status PostgresModelStore::ExportRecords(
    const std::function<Status(const v1::StoreRecord&)>& sink) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // Before the first query: every cursor below reads the one snapshot the
  // transaction takes then, whatever other replicas commit meanwhile.
  SIGHTLINE_RETURN_IF_ERROR(
      db->ExecScript("SET TRANSACTION ISOLATION LEVEL REPEATABLE READ, READ ONLY"));
  v1::StoreRecord record;  // reused: setting one kind clears the previous

  SIGHTLINE_RETURN_IF_ERROR(ForEachRow(
      *db,
      "SELECT id, category, source, idempotency_key, object_types, snapshot_count, object_count,"
      " sha256, created_at_us, namespace, snapshots FROM demonstrations ORDER BY seq",
      [&](const Result& rows, int row) -> Status {
        SIGHTLINE_ASSIGN_OR_RETURN(*record.mutable_demonstration(),
                                   ReadDemonstrationWithSnapshots(rows, row));
        return sink(record);
      }));
  SIGHTLINE_RETURN_IF_ERROR(
      ForEachRow(*db,
                 "SELECT name, version, created_at_us, sha256, bytes, namespace FROM models"
                 " ORDER BY namespace, name, version",
                 [&](const Result& rows, int row) -> Status {
                   SIGHTLINE_ASSIGN_OR_RETURN(
                       *record.mutable_model(),
                       VerifyModel(rows.Text(row, 5), rows.Text(row, 0), rows.Int(row, 1),
                                   rows.Int(row, 2), rows.Text(row, 3), rows.Bytes(row, 4),
                                   /*full=*/true));
                   return sink(record);
                 }));
  SIGHTLINE_RETURN_IF_ERROR(ForEachRow(
      *db, "SELECT name, last_version, namespace FROM model_names ORDER BY namespace, name",
      [&](const Result& rows, int row) -> Status {
        *record.mutable_model_counter() = ReadCounter(rows, row);
        return sink(record);
      }));
  SIGHTLINE_RETURN_IF_ERROR(ForEachRow(
      *db,
      "SELECT id, job, namespace, worker, lease_until_us, updated_at_us FROM jobs ORDER BY seq",
      [&](const Result& rows, int row) -> Status {
        SIGHTLINE_ASSIGN_OR_RETURN(*record.mutable_job(), ReadJobRecord(rows, row));
        return sink(record);
      }));
  SIGHTLINE_RETURN_IF_ERROR(ForEachRow(
      *db,
      "SELECT name, version, created_at_us, sha256, header, namespace, map FROM environments"
      " ORDER BY namespace, name, version",
      [&](const Result& rows, int row) -> Status {
        SIGHTLINE_ASSIGN_OR_RETURN(*record.mutable_environment(), ReadEnvironment(rows, row));
        return sink(record);
      }));
  SIGHTLINE_RETURN_IF_ERROR(ForEachRow(
      *db, "SELECT name, last_version, namespace FROM environment_names ORDER BY namespace, name",
      [&](const Result& rows, int row) -> Status {
        *record.mutable_environment_counter() = ReadCounter(rows, row);
        return sink(record);
      }));
  SIGHTLINE_RETURN_IF_ERROR(
      ForEachRow(*db, "SELECT id, body, namespace FROM search_sessions ORDER BY id",
                 [&](const Result& rows, int row) -> Status {
                   SIGHTLINE_ASSIGN_OR_RETURN(*record.mutable_search(), ReadSearch(rows, row));
                   return sink(record);
                 }));
  SIGHTLINE_RETURN_IF_ERROR(ForEachRow(
      *db, "SELECT id, body FROM tokens ORDER BY seq", [&](const Result& rows, int row) -> Status {
        SIGHTLINE_ASSIGN_OR_RETURN(*record.mutable_token(),
                                   ParseToken(rows.Text(row, 0), rows.Bytes(row, 1)));
        return sink(record);
      }));
  return txn.Commit();
}

Status PostgresModelStore::ImportRecords(
    const std::function<StatusOr<std::optional<v1::StoreRecord>>()>& next) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // Until the commit no replica writes (plain reads go on): the emptiness
  // checked next still holds when the records land.
  SIGHTLINE_RETURN_IF_ERROR(
      db->ExecScript("LOCK TABLE demonstrations, models, model_names, jobs, environments,"
                     " environment_names, search_sessions, tokens IN EXCLUSIVE MODE"));
  {
    SIGHTLINE_ASSIGN_OR_RETURN(
        const Result used,
        db->Exec("SELECT EXISTS (SELECT 1 FROM demonstrations) OR EXISTS (SELECT 1 FROM models)"
                 " OR EXISTS (SELECT 1 FROM model_names) OR EXISTS (SELECT 1 FROM jobs)"
                 " OR EXISTS (SELECT 1 FROM environments)"
                 " OR EXISTS (SELECT 1 FROM environment_names)"
                 " OR EXISTS (SELECT 1 FROM search_sessions) OR EXISTS (SELECT 1 FROM tokens)"));
    if (used.Bool(0, 0)) {
      return Status(Code::kFailedPrecondition, "store is not empty: import into a new store");
    }
  }
  std::optional<std::string> model_name;  // of the first model imported
  for (int64_t index = 1;; ++index) {
    SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<v1::StoreRecord> record, next());
    if (!record.has_value()) break;
    SIGHTLINE_RETURN_IF_ERROR(CheckImportRecord(*record, index));
    if (Status inserted = InsertRecord(*db, *record); !inserted.ok()) {
      // A duplicate id or version is ALREADY_EXISTS (SQLSTATE 23505).
      return Status(inserted.code(), "record " + std::to_string(index) + ": " + inserted.message());
    }
    if (record->has_model() && !model_name.has_value()) model_name = record->model().name();
  }
  if (model_name.has_value()) {
    // Delivered at the commit: running replicas refresh their model caches.
    SIGHTLINE_RETURN_IF_ERROR(
        db->Exec("SELECT pg_notify('sightline_models', $1)", Params().Text(*model_name)).status());
  }
  return txn.Commit();
}

}  // namespace sightline::storage::postgres
