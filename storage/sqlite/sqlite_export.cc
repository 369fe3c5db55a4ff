// SqliteModelStore: the whole store as StoreRecords (sightline admin export
// and import). Export reads one snapshot and streams it row by row; import
// writes every record in one transaction, keeping ids, versions, counters,
// revisions and timestamps, into a store that must be empty.

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "storage/job_rules.h"
#include "storage/records.h"
#include "storage/search_rules.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/demonstration_rows.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/sqlite/token_rows.h"
#include "storage/status_macros.h"
#include "storage/store_records.h"
#include "storage/token_rules.h"

namespace sightline::storage::sqlite {
namespace {

using Sink = std::function<Status(const v1::StoreRecord&)>;

// A deferred (read) transaction, ended on destruction unless End() succeeded.
// In WAL mode it reads one snapshot from its first SELECT to its end, while
// writers carry on.
class ReadTransaction {
 public:
  explicit ReadTransaction(Connection& db) : db_(db) {}
  ~ReadTransaction() {
    if (open_ && db_.InTransaction()) db_.Exec("ROLLBACK");
  }
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

  Status Begin() {
    SIGHTLINE_RETURN_IF_ERROR(db_.Exec("BEGIN"));
    open_ = true;
    return Status::Ok();
  }
  Status End() {
    SIGHTLINE_RETURN_IF_ERROR(db_.Exec("COMMIT"));
    open_ = false;
    return Status::Ok();
  }

 private:
  Connection& db_;
  bool open_ = false;
};

// Steps `sql` and passes each row, as `read_row(row)` -> StatusOr<StoreRecord>
// makes it, to `sink`: one row in memory at a time. The statement is
// finalized on return, before the transaction ends.
template <typename ReadRow>
Status ExportRows(Connection& db, std::string_view sql, ReadRow read_row, const Sink& sink) {
  Statement query = db.Prepare(sql);
  while (true) {
    SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
    if (!row) return Status::Ok();
    SIGHTLINE_ASSIGN_OR_RETURN(const v1::StoreRecord record, read_row(query));
    SIGHTLINE_RETURN_IF_ERROR(sink(record));
  }
}

// A demonstration row (demonstration_rows.h) as a record.
StatusOr<v1::StoreRecord> ReadDemonstrationRecord(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Demonstration demo, ReadDemonstrationWithSnapshots(row));
  v1::StoreRecord record;
  record.mutable_demonstration()->Swap(&demo);
  return record;
}

// (name, version, created_at_us, sha256, bytes, namespace): the full view,
// verified.
StatusOr<v1::StoreRecord> ReadModelRecord(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel model,
                             VerifyModel(row.Text(5), row.Text(0), row.Int(1), row.Int(2),
                                         row.Text(3), row.Blob(4), /*full=*/true));
  v1::StoreRecord record;
  record.mutable_model()->Swap(&model);
  return record;
}

// (name, last_version, namespace) of model_names or environment_names.
void ReadCounter(const Statement& row, v1::VersionCounter& counter) {
  counter.set_name(row.Text(0));
  counter.set_last_version(row.Int(1));
  counter.set_namespace_(row.Text(2));
}

// (id, job, worker, lease_until_us, updated_at_us, namespace).
StatusOr<v1::StoreRecord> ReadJobRecord(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ParseJob(row.Text(0), row.Blob(1)));
  job.set_namespace_(row.Text(5));
  v1::StoreRecord record;
  v1::JobRecord& out = *record.mutable_job();
  out.mutable_job()->Swap(&job);
  out.set_worker(row.Text(2));  // NULL reads as ""
  out.set_lease_until_micros(row.IsNull(3) ? 0 : row.Int(3));
  out.set_updated_at_micros(row.Int(4));
  return record;
}

// (name, version, created_at_us, sha256, header, namespace, map): what
// GetEnvironment returns with cells, the map checked against sha256.
StatusOr<v1::StoreRecord> ReadEnvironmentRecord(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Environment environment,
                             EnvironmentWithoutCells(row.Text(5), row.Text(0), row.Int(1),
                                                     row.Int(2), row.Text(3), row.Blob(4)));
  SIGHTLINE_RETURN_IF_ERROR(AttachCells(environment, row.Blob(6)));
  v1::StoreRecord record;
  record.mutable_environment()->Swap(&environment);
  return record;
}

// (id, body, namespace): the session as GetSearch returns it.
StatusOr<v1::StoreRecord> ReadSearchRecord(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession session, ParseSearch(row.Text(0), row.Blob(1)));
  session.set_namespace_(row.Text(2));
  v1::StoreRecord record;
  record.mutable_search()->Swap(&session);
  return record;
}

// (id, body): the token with its salt and key hash.
StatusOr<v1::StoreRecord> ReadTokenRecord(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::StoredToken token, ParseToken(row.Text(0), row.Blob(1)));
  v1::StoreRecord record;
  record.mutable_token()->Swap(&token);
  return record;
}

// --- Import ---------------------------------------------------------------

Status CheckEmpty(Connection& db) {
  Statement query = db.Prepare(
      "SELECT EXISTS (SELECT 1 FROM demonstrations) OR EXISTS (SELECT 1 FROM models)"
      " OR EXISTS (SELECT 1 FROM model_names) OR EXISTS (SELECT 1 FROM jobs)"
      " OR EXISTS (SELECT 1 FROM environments) OR EXISTS (SELECT 1 FROM environment_names)"
      " OR EXISTS (SELECT 1 FROM search_sessions) OR EXISTS (SELECT 1 FROM tokens)");
  SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
  if (row && query.Int(0) != 0) {
    return Status(Code::kFailedPrecondition, "store is not empty: import into a new store");
  }
  return Status::Ok();
}

// Raises the counter of `name` in namespace `recorded` (as ImportedNamespace
// reads it) in `counter_table` (model_names or environment_names, never user
// input: it is spliced into the SQL) to at least `version`.
Status RaiseCounter(Connection& db, std::string_view counter_table, std::string_view recorded,
                    std::string_view name, int64_t version) {
  Statement upsert = db.Prepare("INSERT INTO " + std::string(counter_table) +
                                " (namespace, name, last_version) VALUES (?1, ?2, ?3)"
                                " ON CONFLICT (namespace, name) DO UPDATE"
                                " SET last_version = MAX(last_version, excluded.last_version)");
  upsert.Bind(1, ImportedNamespace(recorded)).Bind(2, name).Bind(3, version);
  return upsert.Run();
}

Status InsertDemonstration(Connection& db, const v1::Demonstration& demo) {
  SIGHTLINE_ASSIGN_OR_RETURN(const DemonstrationBlobs blobs, DemonstrationBlobsOf(demo));
  Statement insert = db.Prepare(
      "INSERT INTO demonstrations (id, category, source, idempotency_key, object_types,"
      " snapshot_count, object_count, sha256, created_at_us, snapshots, namespace)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
  insert.Bind(1, demo.id()).Bind(2, demo.category()).Bind(3, demo.source());
  if (demo.idempotency_key().empty()) {
    insert.BindNull(4);  // as PutDemonstration: NULLs do not collide under UNIQUE
  } else {
    insert.Bind(4, demo.idempotency_key());
  }
  insert.BindBlob(5, blobs.object_types)
      .Bind(6, int64_t{demo.snapshot_count()})
      .Bind(7, int64_t{demo.object_count()})
      .Bind(8, demo.sha256())
      .Bind(9, TimestampToMicros(demo.created_at()))
      .BindBlob(10, blobs.snapshots)
      .Bind(11, ImportedNamespace(demo.namespace_()));
  return insert.Run();
}

Status InsertModel(Connection& db, const v1::SceneModel& model) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, ModelChecksumBytes(model));
  Statement insert = db.Prepare(
      "INSERT INTO models (name, version, created_at_us, sha256, bytes, namespace)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  insert.Bind(6, ImportedNamespace(model.namespace_()))
      .Bind(1, model.name())
      .Bind(2, model.version())
      .Bind(3, TimestampToMicros(model.created_at()))
      .Bind(4, model.sha256())
      .BindBlob(5, bytes);
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  // A file without counter records still never hands this number out again.
  return RaiseCounter(db, "model_names", model.namespace_(), model.name(), model.version());
}

Status InsertJob(Connection& db, const v1::JobRecord& record) {
  const v1::Job& job = record.job();
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(job));
  Statement insert = db.Prepare(
      "INSERT INTO jobs (id, category, state, worker, lease_until_us, job, created_at_us,"
      " updated_at_us, namespace) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  insert.Bind(1, job.id()).Bind(2, job.category()).Bind(3, int64_t{job.state()});
  if (record.worker().empty()) {  // as WriteJobLocked: no holder, no lease
    insert.BindNull(4).BindNull(5);
  } else {
    insert.Bind(4, record.worker()).Bind(5, record.lease_until_micros());
  }
  insert.BindBlob(6, bytes)
      .Bind(7, TimestampToMicros(job.created_at()))
      .Bind(8, record.updated_at_micros())
      .Bind(9, ImportedNamespace(job.namespace_()));
  return insert.Run();
}

Status InsertEnvironment(Connection& db, const v1::Environment& environment) {
  SIGHTLINE_ASSIGN_OR_RETURN(const EnvironmentBlobs blobs, EnvironmentBlobsOf(environment));
  Statement insert = db.Prepare(
      "INSERT INTO environments (name, version, created_at_us, sha256, header, map, namespace)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  insert.Bind(1, environment.name())
      .Bind(2, environment.version())
      .Bind(3, TimestampToMicros(environment.created_at()))
      .Bind(4, environment.sha256())
      .BindBlob(5, blobs.header)
      .BindBlob(6, blobs.map)
      .Bind(7, ImportedNamespace(environment.namespace_()));
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  return RaiseCounter(db, "environment_names", environment.namespace_(), environment.name(),
                      environment.version());
}

Status InsertSearch(Connection& db, const v1::SearchSession& session) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, SearchBodyOf(session));
  Statement insert = db.Prepare(
      "INSERT INTO search_sessions (id, revision, state, created_at_us, updated_at_us, body,"
      " namespace, environment, environment_version) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  insert.Bind(1, session.id())
      .Bind(2, session.revision())
      .Bind(3, int64_t{session.state()})
      .Bind(4, TimestampToMicros(session.created_at()))
      .Bind(5, TimestampToMicros(session.updated_at()))
      .BindBlob(6, body)
      .Bind(7, ImportedNamespace(session.namespace_()))
      .Bind(8, session.environment())
      .Bind(9, session.environment_version());
  return insert.Run();
}

// Writes one record that passed CheckImportRecord.
Status InsertRecord(Connection& db, const v1::StoreRecord& record) {
  switch (record.record_case()) {
    case v1::StoreRecord::kDemonstration:
      return InsertDemonstration(db, record.demonstration());
    case v1::StoreRecord::kModel:
      return InsertModel(db, record.model());
    case v1::StoreRecord::kModelCounter:
      return RaiseCounter(db, "model_names", record.model_counter().namespace_(),
                          record.model_counter().name(), record.model_counter().last_version());
    case v1::StoreRecord::kJob:
      return InsertJob(db, record.job());
    case v1::StoreRecord::kEnvironment:
      return InsertEnvironment(db, record.environment());
    case v1::StoreRecord::kEnvironmentCounter:
      return RaiseCounter(db, "environment_names", record.environment_counter().namespace_(),
                          record.environment_counter().name(),
                          record.environment_counter().last_version());
    case v1::StoreRecord::kSearch:
      return InsertSearch(db, record.search());
    case v1::StoreRecord::kToken:
      return InsertTokenRow(db, record.token());
    case v1::StoreRecord::kHeader:
    case v1::StoreRecord::kTrailer:
    case v1::StoreRecord::RECORD_NOT_SET:
      break;
  }
  // CheckImportRecord refuses these first.
  return Status(Code::kInternal, "not a data record");
}

// "<what>" of a record, for the "record <index> (<what>): ..." messages.
std::string Describe(const v1::StoreRecord& record) {
  switch (record.record_case()) {
    case v1::StoreRecord::kDemonstration:
      return "demonstration '" + record.demonstration().id() + "'";
    case v1::StoreRecord::kModel:
      return "model '" + record.model().name() + "' version " +
             std::to_string(record.model().version());
    case v1::StoreRecord::kModelCounter:
      return "model counter '" + record.model_counter().name() + "'";
    case v1::StoreRecord::kJob:
      return "job '" + record.job().job().id() + "'";
    case v1::StoreRecord::kEnvironment:
      return "environment '" + record.environment().name() + "' version " +
             std::to_string(record.environment().version());
    case v1::StoreRecord::kEnvironmentCounter:
      return "environment counter '" + record.environment_counter().name() + "'";
    case v1::StoreRecord::kSearch:
      return "search session '" + record.search().id() + "'";
    case v1::StoreRecord::kToken:
      return "token '" + record.token().token().id() + "'";
    case v1::StoreRecord::kHeader:
    case v1::StoreRecord::kTrailer:
    case v1::StoreRecord::RECORD_NOT_SET:
      break;
  }
  return "no data";
}

}  // namespace

Status SqliteModelStore::CheckIntegrity() {
  std::lock_guard lock(mu_);
  // Each check's rows, "ok" alone when integrity_check finds nothing. A page
  // so damaged that a check cannot even step through it is reported too.
  const auto problems_of = [&](std::string_view pragma,
                               const std::function<std::string(const Statement&)>& problem) {
    std::string problems;
    Statement check = db_->Prepare(pragma);
    while (true) {
      StatusOr<bool> row = check.Step();
      if (!row.ok()) return problems + "; " + row.status().message();
      if (!*row) return problems;
      problems += problem(check);
    }
  };
  const std::string problems =
      problems_of("PRAGMA integrity_check",
                  [](const Statement& row) {
                    const std::string line = row.Text(0);
                    return line == "ok" ? std::string() : "; " + line;
                  }) +
      problems_of("PRAGMA foreign_key_check", [](const Statement& row) {
        return "; a row of " + row.Text(0) + " refers to a missing row of " + row.Text(2);
      });
  if (problems.empty()) return Status::Ok();
  return Status(Code::kDataLoss, "SQLite integrity check: " + problems.substr(2));
}

Status SqliteModelStore::ExportRecords(const Sink& sink) {
  // mu_ is held throughout: `sink` must not call back into this store.
  std::lock_guard lock(mu_);
  ReadTransaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_RETURN_IF_ERROR(ExportRows(
      *db_,
      "SELECT id, category, source, idempotency_key, object_types, snapshot_count, object_count,"
      " sha256, created_at_us, namespace, snapshots FROM demonstrations ORDER BY seq",
      ReadDemonstrationRecord, sink));
  SIGHTLINE_RETURN_IF_ERROR(
      ExportRows(*db_,
                 "SELECT name, version, created_at_us, sha256, bytes, namespace FROM models"
                 " ORDER BY namespace, name, version",
                 ReadModelRecord, sink));
  SIGHTLINE_RETURN_IF_ERROR(ExportRows(
      *db_, "SELECT name, last_version, namespace FROM model_names ORDER BY namespace, name",
      [](const Statement& row) -> StatusOr<v1::StoreRecord> {
        v1::StoreRecord record;
        ReadCounter(row, *record.mutable_model_counter());
        return record;
      },
      sink));
  SIGHTLINE_RETURN_IF_ERROR(ExportRows(
      *db_,
      "SELECT id, job, worker, lease_until_us, updated_at_us, namespace FROM jobs ORDER BY seq",
      ReadJobRecord, sink));
  SIGHTLINE_RETURN_IF_ERROR(
      ExportRows(*db_,
                 "SELECT name, version, created_at_us, sha256, header, namespace, map"
                 " FROM environments ORDER BY namespace, name, version",
                 ReadEnvironmentRecord, sink));
  SIGHTLINE_RETURN_IF_ERROR(ExportRows(
      *db_, "SELECT name, last_version, namespace FROM environment_names ORDER BY namespace, name",
      [](const Statement& row) -> StatusOr<v1::StoreRecord> {
        v1::StoreRecord record;
        ReadCounter(row, *record.mutable_environment_counter());
        return record;
      },
      sink));
  SIGHTLINE_RETURN_IF_ERROR(ExportRows(
      *db_, "SELECT id, body, namespace FROM search_sessions ORDER BY id", ReadSearchRecord, sink));
  SIGHTLINE_RETURN_IF_ERROR(
      ExportRows(*db_, "SELECT id, body FROM tokens ORDER BY seq", ReadTokenRecord, sink));
  return txn.End();
}

Status SqliteModelStore::ImportRecords(
    const std::function<StatusOr<std::optional<v1::StoreRecord>>()>& next) {
  std::lock_guard lock(mu_);
  // One write transaction: any error below returns, and the destructor rolls
  // everything back.
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_RETURN_IF_ERROR(CheckEmpty(*db_));
  for (int64_t index = 1;; ++index) {
    SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<v1::StoreRecord> record, next());
    if (!record.has_value()) break;
    SIGHTLINE_RETURN_IF_ERROR(CheckImportRecord(*record, index));
    if (Status inserted = InsertRecord(*db_, *record); !inserted.ok()) {
      // ALREADY_EXISTS for a duplicate id, version or idempotency key.
      return Status(inserted.code(), "record " + std::to_string(index) + " (" + Describe(*record) +
                                         "): " + inserted.message());
    }
  }
  return txn.Commit();
}

}  // namespace sightline::storage::sqlite
