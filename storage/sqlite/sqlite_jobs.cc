// SqliteModelStore: learning jobs. A job is held by the worker named in its
// row until its lease runs out; any worker may then claim it again, and the
// old holder's writes are refused.

#include <limits>
#include <string>
#include <utility>

#include "storage/page_token.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/read_page.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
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

// A row starting (id, job, ...).
StatusOr<v1::Job> ReadJob(const Statement& row) {
  v1::Job job;
  if (!job.ParseFromString(row.Blob(1))) {
    return Status(Code::kDataLoss, "job " + row.Text(0) + ": unreadable");
  }
  return job;
}

bool Finished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

}  // namespace

StatusOr<v1::Job> SqliteModelStore::LoadJobLocked(std::string_view id) {
  Statement query = db_->Prepare("SELECT id, job FROM jobs WHERE id = ?1");
  query.Bind(1, id);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return Status(Code::kNotFound, "job '" + std::string(id) + "' not found");
  return ReadJob(query);
}

StatusOr<v1::Job> SqliteModelStore::LoadHeldJobLocked(std::string_view worker,
                                                      std::string_view id) {
  Statement query = db_->Prepare("SELECT id, job, worker FROM jobs WHERE id = ?1");
  query.Bind(1, id);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return Status(Code::kNotFound, "job '" + std::string(id) + "' not found");
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(query));
  const std::string holder = query.Text(2);  // NULL reads as "": nobody
  if (job.state() != v1::JOB_STATE_RUNNING || holder != worker) {
    return Status(Code::kFailedPrecondition,
                  "job " + job.id() + " is not held by worker '" + std::string(worker) +
                      "' (state " + v1::JobState_Name(job.state()) +
                      (holder.empty() ? "" : ", held by '" + holder + "'") + ")");
  }
  return job;
}

Status SqliteModelStore::WriteJobLocked(const v1::Job& job, std::string_view worker,
                                        int64_t lease_until_us, int64_t now_us) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(job));
  Statement update = db_->Prepare(
      "UPDATE jobs SET state = ?2, worker = ?3, lease_until_us = ?4, job = ?5, updated_at_us = ?6"
      " WHERE id = ?1");
  update.Bind(1, job.id()).Bind(2, int64_t{job.state()});
  if (worker.empty()) {
    update.BindNull(3).BindNull(4);
  } else {
    update.Bind(3, worker).Bind(4, lease_until_us);
  }
  update.BindBlob(5, bytes).Bind(6, now_us);
  return update.Run();
}

StatusOr<v1::Job> SqliteModelStore::CreateJob(const v1::Job& job) {
  v1::Job stored;
  stored.set_category(job.category().empty() ? job.request().category() : job.category());
  *stored.mutable_request() = job.request();
  stored.set_state(v1::JOB_STATE_QUEUED);
  SIGHTLINE_ASSIGN_OR_RETURN(*stored.mutable_id(), NewId("job-"));
  const int64_t now = NowMicros();
  *stored.mutable_created_at() = MicrosToTimestamp(now);
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(stored));

  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  Statement insert = db_->Prepare(
      "INSERT INTO jobs (id, category, state, job, created_at_us, updated_at_us)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?5)");
  insert.Bind(1, stored.id())
      .Bind(2, stored.category())
      .Bind(3, int64_t{stored.state()})
      .BindBlob(4, bytes)
      .Bind(5, now);
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<v1::Job> SqliteModelStore::GetJob(std::string_view id) {
  std::lock_guard lock(mu_);
  return LoadJobLocked(id);
}

StatusOr<Page<v1::Job>> SqliteModelStore::ListJobs(std::string_view category,
                                                   const PageRequest& page) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> before,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      category.empty() ? "SELECT id, job, seq FROM jobs WHERE seq < ?1 ORDER BY seq DESC LIMIT ?2"
                       : "SELECT id, job, seq FROM jobs WHERE seq < ?1 AND category = ?3"
                         " ORDER BY seq DESC LIMIT ?2");
  query.Bind(1, before.value_or(std::numeric_limits<int64_t>::max())).Bind(2, int64_t{size} + 1);
  if (!category.empty()) query.Bind(3, category);
  return ReadPage<v1::Job>(query, size, ReadJob, [](const Statement& row) {
    return EncodePageToken(kListing, row.Int(2));
  });
}

StatusOr<std::optional<v1::Job>> SqliteModelStore::ClaimJob(std::string_view worker,
                                                            std::chrono::seconds lease) {
  SIGHTLINE_RETURN_IF_ERROR(CheckWorker(worker));
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t lease_us, LeaseMicros(lease));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  const int64_t now = NowMicros();
  v1::Job job;
  {
    Statement query = db_->Prepare(
        "SELECT id, job FROM jobs"
        " WHERE state = ?1 OR (state = ?2 AND lease_until_us <= ?3)"
        " ORDER BY seq LIMIT 1");
    query.Bind(1, int64_t{v1::JOB_STATE_QUEUED})
        .Bind(2, int64_t{v1::JOB_STATE_RUNNING})
        .Bind(3, now);
    SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
    if (!found) return std::optional<v1::Job>();
    SIGHTLINE_ASSIGN_OR_RETURN(job, ReadJob(query));
  }
  // A job taken over from a dead worker starts over: its progress is stale.
  job.set_state(v1::JOB_STATE_RUNNING);
  job.clear_progress();
  *job.mutable_started_at() = MicrosToTimestamp(now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(job, worker, now + lease_us, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::optional<v1::Job>(std::move(job));
}

Status SqliteModelStore::UpdateJob(std::string_view worker, const v1::Job& job,
                                   std::chrono::seconds lease) {
  if (job.state() != v1::JOB_STATE_RUNNING && job.state() != v1::JOB_STATE_FAILED) {
    return Status(Code::kInvalidArgument, "job.state: UpdateJob writes RUNNING or FAILED, got " +
                                              v1::JobState_Name(job.state()) +
                                              " (CompleteJob finishes a job)");
  }
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t lease_us, LeaseMicros(lease));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, LoadHeldJobLocked(worker, job.id()));
  const int64_t now = NowMicros();
  *stored.mutable_progress() = job.progress();
  if (job.state() == v1::JOB_STATE_FAILED) {
    stored.set_state(v1::JOB_STATE_FAILED);
    stored.set_error_code(job.error_code());
    stored.set_error_message(job.error_message());
    *stored.mutable_finished_at() = MicrosToTimestamp(now);
    SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(stored, "", 0, now));
  } else {
    SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(stored, worker, now + lease_us, now));
  }
  return txn.Commit();
}

StatusOr<v1::SceneModel> SqliteModelStore::CompleteJob(std::string_view worker, const v1::Job& job,
                                                       const v1::SceneModel& model) {
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, LoadHeldJobLocked(worker, job.id()));
  v1::SceneModel to_store = model;
  to_store.set_job_id(stored.id());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel written, InsertModelLocked(std::move(to_store)));
  const int64_t now = NowMicros();
  stored.set_state(v1::JOB_STATE_SUCCEEDED);
  stored.set_model_version(written.version());
  *stored.mutable_progress() = job.progress();
  *stored.mutable_summary() = job.has_summary() ? job.summary() : written.summary();
  *stored.mutable_finished_at() = MicrosToTimestamp(now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(stored, "", 0, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return written;
}

StatusOr<v1::Job> SqliteModelStore::CancelJob(std::string_view id) {
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, LoadJobLocked(id));
  if (Finished(job.state())) return job;
  const int64_t now = NowMicros();
  job.set_state(v1::JOB_STATE_CANCELLED);
  *job.mutable_finished_at() = MicrosToTimestamp(now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(job, "", 0, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return job;
}

Status SqliteModelStore::ReleaseJobs(std::string_view worker) {
  SIGHTLINE_RETURN_IF_ERROR(CheckWorker(worker));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  std::vector<v1::Job> held;
  {
    Statement query = db_->Prepare("SELECT id, job FROM jobs WHERE state = ?1 AND worker = ?2");
    query.Bind(1, int64_t{v1::JOB_STATE_RUNNING}).Bind(2, worker);
    while (true) {
      SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
      if (!row) break;
      SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(query));
      held.push_back(std::move(job));
    }
  }
  const int64_t now = NowMicros();
  for (v1::Job& job : held) {
    // Back to how CreateJob left it, so the next claim starts cleanly.
    job.set_state(v1::JOB_STATE_QUEUED);
    job.clear_progress();
    job.clear_started_at();
    SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(job, "", 0, now));
  }
  return txn.Commit();
}

}  // namespace sightline::storage::sqlite
