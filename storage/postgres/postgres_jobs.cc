// PostgresModelStore: learning jobs. A job is held by the worker named in its
// row until its lease runs out; any worker may then claim it again, and the
// old holder's writes are refused. Replicas claim with FOR UPDATE SKIP LOCKED,
// so two never get the same job; every other write locks the job's row
// (FOR UPDATE) before checking its holder and state. The queue spans every
// namespace: workers learn for all of them, each job in its own.

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "storage/job_rules.h"
#include "storage/page_token.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/read_page.h"
#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

constexpr std::string_view kListing = "jobs";

// Row `row` of (id, job, namespace, ...). The namespace is the column's: a
// job stored before namespaces does not name it in its bytes.
StatusOr<v1::Job> ReadJob(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ParseJob(rows.Text(row, 0), rows.Bytes(row, 1)));
  job.set_namespace_(rows.Text(row, 2));
  return job;
}

// Inside a transaction on `db`: the job of namespace `space`, its row locked
// until the transaction ends.
StatusOr<v1::Job> LockJob(Connection& db, std::string_view space, std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db.Exec("SELECT id, job, namespace FROM jobs WHERE id = $1 AND namespace = $2 FOR UPDATE",
              Params().Text(id).Text(space)));
  if (rows.rows() == 0) return JobNotFound(id);
  return ReadJob(rows, 0);
}

// As LockJob in any namespace (workers serve them all), and
// FAILED_PRECONDITION unless `worker` holds the job.
StatusOr<v1::Job> LockHeldJob(Connection& db, std::string_view worker, std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db.Exec("SELECT id, job, namespace, worker FROM jobs WHERE id = $1 FOR UPDATE",
              Params().Text(id)));
  if (rows.rows() == 0) return JobNotFound(id);
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(rows, 0));
  const std::string holder = rows.IsNull(0, 3) ? "" : rows.Text(0, 3);  // NULL: nobody
  SIGHTLINE_RETURN_IF_ERROR(CheckHeldBy(job, holder, worker));
  return job;
}

// Rewrites the job's row; an empty `worker` leaves it held by nobody.
Status WriteJob(Connection& db, const v1::Job& job, std::string_view worker, int64_t lease_until_us,
                int64_t now_us) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(job));
  Params params;
  params.Text(job.id()).Int(int64_t{job.state()});
  if (worker.empty()) {
    params.Null().Null();
  } else {
    params.Text(worker).Int(lease_until_us);
  }
  params.Bytes(bytes).Int(now_us);
  return db
      .Exec(
          "UPDATE jobs SET state = $2, worker = $3, lease_until_us = $4, job = $5,"
          " updated_at_us = $6 WHERE id = $1",
          params)
      .status();
}

}  // namespace

StatusOr<v1::Job> PostgresModelStore::CreateJob(std::string_view space, const v1::Job& job) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  const int64_t now = NowMicros();
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, NewJob(job, now));
  stored.set_namespace_(std::string(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(stored));

  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  // One statement: a transaction of its own.
  SIGHTLINE_RETURN_IF_ERROR(
      db->Exec("INSERT INTO jobs (id, namespace, category, state, job, created_at_us,"
               " updated_at_us) VALUES ($1, $2, $3, $4, $5, $6, $6)",
               Params()
                   .Text(stored.id())
                   .Text(space)
                   .Text(stored.category())
                   .Int(int64_t{stored.state()})
                   .Bytes(bytes)
                   .Int(now))
          .status());
  return stored;
}

StatusOr<v1::Job> PostgresModelStore::GetJob(std::string_view space, std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT id, job, namespace FROM jobs WHERE id = $1 AND namespace = $2",
               Params().Text(id).Text(space)));
  if (rows.rows() == 0) return JobNotFound(id);
  return ReadJob(rows, 0);
}

StatusOr<Page<v1::Job>> PostgresModelStore::ListJobs(std::string_view space,
                                                     std::string_view category,
                                                     const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> before,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  Params params;
  params.Int(before.value_or(std::numeric_limits<int64_t>::max()))
      .Int(int64_t{size} + 1)
      .Text(space);
  if (!category.empty()) params.Text(category);
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec(category.empty() ? "SELECT id, job, namespace, seq FROM jobs"
                                  " WHERE seq < $1 AND namespace = $3 ORDER BY seq DESC LIMIT $2"
                                : "SELECT id, job, namespace, seq FROM jobs"
                                  " WHERE seq < $1 AND namespace = $3 AND category = $4"
                                  " ORDER BY seq DESC LIMIT $2",
               params));
  return ReadPage<v1::Job>(rows, size, ReadJob, [](const Result& r, int row) {
    return EncodePageToken(kListing, r.Int(row, 3));
  });
}

StatusOr<int64_t> PostgresModelStore::CountUnfinishedJobs(std::string_view space) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  const Params states =
      Params().Int(int64_t{v1::JOB_STATE_QUEUED}).Int(int64_t{v1::JOB_STATE_RUNNING});
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      space.empty()
          ? db->Exec("SELECT COUNT(*) FROM jobs WHERE state IN ($1, $2)", states)
          : db->Exec("SELECT COUNT(*) FROM jobs WHERE state IN ($1, $2) AND namespace = $3",
                     Params(states).Text(space)));
  return rows.Int(0, 0);
}

StatusOr<std::optional<v1::Job>> PostgresModelStore::ClaimJob(std::string_view worker,
                                                              std::chrono::seconds lease) {
  SIGHTLINE_RETURN_IF_ERROR(CheckWorker(worker));
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t lease_us, LeaseMicros(lease));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  const int64_t now = NowMicros();
  v1::Job job;
  {
    // SKIP LOCKED: a row another replica is claiming (or cancelling, ...)
    // right now is passed over, not waited for; one it has just claimed no
    // longer matches when re-checked after its commit.
    SIGHTLINE_ASSIGN_OR_RETURN(const Result rows,
                               db->Exec("SELECT j.id, j.job, j.namespace FROM jobs j"
                                        " LEFT JOIN job_turns t ON t.namespace = j.namespace"
                                        " WHERE j.state = $1"
                                        " OR (j.state = $2 AND j.lease_until_us <= $3)"
                                        " ORDER BY COALESCE(t.last_claim_us, 0), j.seq LIMIT 1"
                                        " FOR UPDATE OF j SKIP LOCKED",
                                        Params()
                                            .Int(int64_t{v1::JOB_STATE_QUEUED})
                                            .Int(int64_t{v1::JOB_STATE_RUNNING})
                                            .Int(now)));
    if (rows.rows() == 0) return std::optional<v1::Job>();
    SIGHTLINE_ASSIGN_OR_RETURN(job, ReadJob(rows, 0));
  }
  SIGHTLINE_RETURN_IF_ERROR(
      db->Exec("INSERT INTO job_turns (namespace, last_claim_us) VALUES ($1, $2)"
               " ON CONFLICT (namespace) DO UPDATE SET last_claim_us = excluded.last_claim_us",
               Params().Text(job.namespace_()).Int(now))
          .status());
  MarkClaimed(job, now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, job, worker, now + lease_us, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::optional<v1::Job>(std::move(job));
}

Status PostgresModelStore::UpdateJob(std::string_view worker, const v1::Job& job,
                                     std::chrono::seconds lease) {
  SIGHTLINE_RETURN_IF_ERROR(CheckUpdateState(job));
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t lease_us, LeaseMicros(lease));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, LockHeldJob(*db, worker, job.id()));
  const int64_t now = NowMicros();
  ApplyUpdate(stored, job, now);
  // A failed job is let go of; a running one keeps its worker, lease extended.
  SIGHTLINE_RETURN_IF_ERROR(
      WriteJob(*db, stored, IsFinished(stored.state()) ? "" : worker, now + lease_us, now));
  return txn.Commit();
}

StatusOr<v1::SceneModel> PostgresModelStore::CompleteJob(std::string_view worker,
                                                         const v1::Job& job,
                                                         const v1::SceneModel& model) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // Locked first, so the job cannot be cancelled or taken over between the
  // check and the commit; model and job are written together or not at all.
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, LockHeldJob(*db, worker, job.id()));
  v1::SceneModel to_store = model;
  to_store.set_job_id(stored.id());
  // In the namespace of the stored job, whatever `job` names.
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel written,
                             InsertModel(*db, stored.namespace_(), std::move(to_store)));
  const int64_t now = NowMicros();
  MarkSucceeded(stored, job, written, now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, stored, "", 0, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return written;
}

StatusOr<v1::Job> PostgresModelStore::CancelJob(std::string_view space, std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, LockJob(*db, space, id));
  if (IsFinished(job.state())) return job;
  const int64_t now = NowMicros();
  MarkCancelled(job, now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, job, "", 0, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return job;
}

Status PostgresModelStore::ReleaseJobs(std::string_view worker) {
  SIGHTLINE_RETURN_IF_ERROR(CheckWorker(worker));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  std::vector<v1::Job> held;
  {
    // Locked in seq order, as every other multi-row locker of jobs would.
    SIGHTLINE_ASSIGN_OR_RETURN(const Result rows,
                               db->Exec("SELECT id, job, namespace FROM jobs"
                                        " WHERE state = $1 AND worker = $2"
                                        " ORDER BY seq FOR UPDATE",
                                        Params().Int(int64_t{v1::JOB_STATE_RUNNING}).Text(worker)));
    for (int row = 0; row < rows.rows(); ++row) {
      SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(rows, row));
      held.push_back(std::move(job));
    }
  }
  const int64_t now = NowMicros();
  for (v1::Job& job : held) {
    MarkQueued(job);
    SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, job, "", 0, now));
  }
  return txn.Commit();
}

}  // namespace sightline::storage::postgres
