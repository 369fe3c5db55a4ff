// PostgresModelStore: learning jobs. A job is held by the worker named in its
// row until its lease runs out; any worker may then claim it again, and the
// old holder's writes are refused. Replicas claim with FOR UPDATE SKIP LOCKED,
// so two never get the same job; every other write locks the job's row
// (FOR UPDATE) before checking its holder and state.

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "storage/page_token.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/read_page.h"
#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

constexpr std::string_view kListing = "jobs";
// Keeps now + lease far from int64 overflow; a week is beyond any sensible
// renewal interval.
constexpr std::chrono::seconds kMaxLease = std::chrono::hours(24 * 7);

StatusOr<int64_t> LeaseMicros(std::chrono::seconds lease) {
  if (lease < std::chrono::seconds(0) || lease > kMaxLease) {
    return Status(Code::kInvalidArgument, "lease: must be between 0 and " +
                                              std::to_string(kMaxLease.count()) + " s, got " +
                                              std::to_string(lease.count()) + " s");
  }
  return std::chrono::duration_cast<std::chrono::microseconds>(lease).count();
}

Status CheckWorker(std::string_view worker) {
  if (!worker.empty()) return Status::Ok();
  return Status(Code::kInvalidArgument, "worker: required");
}

Status NotFound(std::string_view id) {
  return Status(Code::kNotFound, "job '" + std::string(id) + "' not found");
}

// Row `row` of (id, job, ...).
StatusOr<v1::Job> ReadJob(const Result& rows, int row) {
  v1::Job job;
  if (!job.ParseFromString(rows.Bytes(row, 1))) {
    return Status(Code::kDataLoss, "job " + rows.Text(row, 0) + ": unreadable");
  }
  return job;
}

bool Finished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

// Inside a transaction on `db`: the job, its row locked until the
// transaction ends.
StatusOr<v1::Job> LockJob(Connection& db, std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db.Exec("SELECT id, job FROM jobs WHERE id = $1 FOR UPDATE", Params().Text(id)));
  if (rows.rows() == 0) return NotFound(id);
  return ReadJob(rows, 0);
}

// As LockJob, and FAILED_PRECONDITION unless `worker` holds the job.
StatusOr<v1::Job> LockHeldJob(Connection& db, std::string_view worker, std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db.Exec("SELECT id, job, worker FROM jobs WHERE id = $1 FOR UPDATE", Params().Text(id)));
  if (rows.rows() == 0) return NotFound(id);
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(rows, 0));
  const std::string holder = rows.IsNull(0, 2) ? "" : rows.Text(0, 2);  // NULL: nobody
  if (job.state() != v1::JOB_STATE_RUNNING || holder != worker) {
    return Status(Code::kFailedPrecondition,
                  "job " + job.id() + " is not held by worker '" + std::string(worker) +
                      "' (state " + v1::JobState_Name(job.state()) +
                      (holder.empty() ? "" : ", held by '" + holder + "'") + ")");
  }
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

StatusOr<v1::Job> PostgresModelStore::CreateJob(const v1::Job& job) {
  v1::Job stored;
  stored.set_category(job.category().empty() ? job.request().category() : job.category());
  *stored.mutable_request() = job.request();
  stored.set_state(v1::JOB_STATE_QUEUED);
  SIGHTLINE_ASSIGN_OR_RETURN(*stored.mutable_id(), NewId("job-"));
  const int64_t now = NowMicros();
  *stored.mutable_created_at() = MicrosToTimestamp(now);
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(stored));

  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  // One statement: a transaction of its own.
  SIGHTLINE_RETURN_IF_ERROR(
      db->Exec("INSERT INTO jobs (id, category, state, job, created_at_us, updated_at_us)"
               " VALUES ($1, $2, $3, $4, $5, $5)",
               Params()
                   .Text(stored.id())
                   .Text(stored.category())
                   .Int(int64_t{stored.state()})
                   .Bytes(bytes)
                   .Int(now))
          .status());
  return stored;
}

StatusOr<v1::Job> PostgresModelStore::GetJob(std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(const Result rows,
                             db->Exec("SELECT id, job FROM jobs WHERE id = $1", Params().Text(id)));
  if (rows.rows() == 0) return NotFound(id);
  return ReadJob(rows, 0);
}

StatusOr<Page<v1::Job>> PostgresModelStore::ListJobs(std::string_view category,
                                                     const PageRequest& page) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> before,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  Params params;
  params.Int(before.value_or(std::numeric_limits<int64_t>::max())).Int(int64_t{size} + 1);
  if (!category.empty()) params.Text(category);
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec(category.empty()
                   ? "SELECT id, job, seq FROM jobs WHERE seq < $1 ORDER BY seq DESC LIMIT $2"
                   : "SELECT id, job, seq FROM jobs WHERE seq < $1 AND category = $3"
                     " ORDER BY seq DESC LIMIT $2",
               params));
  return ReadPage<v1::Job>(rows, size, ReadJob, [](const Result& r, int row) {
    return EncodePageToken(kListing, r.Int(row, 2));
  });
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
                               db->Exec("SELECT id, job FROM jobs"
                                        " WHERE state = $1 OR (state = $2 AND lease_until_us <= $3)"
                                        " ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED",
                                        Params()
                                            .Int(int64_t{v1::JOB_STATE_QUEUED})
                                            .Int(int64_t{v1::JOB_STATE_RUNNING})
                                            .Int(now)));
    if (rows.rows() == 0) return std::optional<v1::Job>();
    SIGHTLINE_ASSIGN_OR_RETURN(job, ReadJob(rows, 0));
  }
  // A job taken over from a dead worker starts over: its progress is stale.
  job.set_state(v1::JOB_STATE_RUNNING);
  job.clear_progress();
  *job.mutable_started_at() = MicrosToTimestamp(now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, job, worker, now + lease_us, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::optional<v1::Job>(std::move(job));
}

Status PostgresModelStore::UpdateJob(std::string_view worker, const v1::Job& job,
                                     std::chrono::seconds lease) {
  if (job.state() != v1::JOB_STATE_RUNNING && job.state() != v1::JOB_STATE_FAILED) {
    return Status(Code::kInvalidArgument, "job.state: UpdateJob writes RUNNING or FAILED, got " +
                                              v1::JobState_Name(job.state()) +
                                              " (CompleteJob finishes a job)");
  }
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t lease_us, LeaseMicros(lease));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, LockHeldJob(*db, worker, job.id()));
  const int64_t now = NowMicros();
  *stored.mutable_progress() = job.progress();
  if (job.state() == v1::JOB_STATE_FAILED) {
    stored.set_state(v1::JOB_STATE_FAILED);
    stored.set_error_code(job.error_code());
    stored.set_error_message(job.error_message());
    *stored.mutable_finished_at() = MicrosToTimestamp(now);
    SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, stored, "", 0, now));
  } else {
    SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, stored, worker, now + lease_us, now));
  }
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
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel written, InsertModel(*db, std::move(to_store)));
  const int64_t now = NowMicros();
  stored.set_state(v1::JOB_STATE_SUCCEEDED);
  stored.set_model_version(written.version());
  *stored.mutable_progress() = job.progress();
  *stored.mutable_summary() = job.has_summary() ? job.summary() : written.summary();
  *stored.mutable_finished_at() = MicrosToTimestamp(now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, stored, "", 0, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return written;
}

StatusOr<v1::Job> PostgresModelStore::CancelJob(std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, LockJob(*db, id));
  if (Finished(job.state())) return job;
  const int64_t now = NowMicros();
  job.set_state(v1::JOB_STATE_CANCELLED);
  *job.mutable_finished_at() = MicrosToTimestamp(now);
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
                               db->Exec("SELECT id, job FROM jobs WHERE state = $1 AND worker = $2"
                                        " ORDER BY seq FOR UPDATE",
                                        Params().Int(int64_t{v1::JOB_STATE_RUNNING}).Text(worker)));
    for (int row = 0; row < rows.rows(); ++row) {
      SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(rows, row));
      held.push_back(std::move(job));
    }
  }
  const int64_t now = NowMicros();
  for (v1::Job& job : held) {
    // Back to how CreateJob left it, so the next claim starts cleanly.
    job.set_state(v1::JOB_STATE_QUEUED);
    job.clear_progress();
    job.clear_started_at();
    SIGHTLINE_RETURN_IF_ERROR(WriteJob(*db, job, "", 0, now));
  }
  return txn.Commit();
}

}  // namespace sightline::storage::postgres
