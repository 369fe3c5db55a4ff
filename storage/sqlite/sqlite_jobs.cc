// SqliteModelStore: learning jobs. A job is held by the worker named in its
// row until its lease runs out; any worker may then claim it again, and the
// old holder's writes are refused.

#include <limits>
#include <string>
#include <utility>

#include "storage/job_rules.h"
#include "storage/page_token.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/read_page.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

constexpr std::string_view kListing = "jobs";

// A row starting (id, job, namespace, ...).
StatusOr<v1::Job> ReadJob(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ParseJob(row.Text(0), row.Blob(1)));
  job.set_namespace_(row.Text(2));
  return job;
}

}  // namespace

StatusOr<v1::Job> SqliteModelStore::LoadJobLocked(std::string_view space, std::string_view id) {
  Statement query =
      db_->Prepare("SELECT id, job, namespace FROM jobs WHERE id = ?1 AND namespace = ?2");
  query.Bind(1, id).Bind(2, space);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return JobNotFound(id);
  return ReadJob(query);
}

StatusOr<v1::Job> SqliteModelStore::LoadHeldJobLocked(std::string_view worker,
                                                      std::string_view id) {
  Statement query = db_->Prepare("SELECT id, job, namespace, worker FROM jobs WHERE id = ?1");
  query.Bind(1, id);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return JobNotFound(id);
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, ReadJob(query));
  SIGHTLINE_RETURN_IF_ERROR(CheckHeldBy(job, query.Text(3), worker));  // NULL reads as ""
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

StatusOr<v1::Job> SqliteModelStore::CreateJob(std::string_view space, const v1::Job& job) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  const int64_t now = NowMicros();
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, NewJob(job, now));
  stored.set_namespace_(std::string(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, DeterministicBytes(stored));

  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  Statement insert = db_->Prepare(
      "INSERT INTO jobs (id, category, state, job, created_at_us, updated_at_us, namespace)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?5, ?6)");
  insert.Bind(1, stored.id())
      .Bind(2, stored.category())
      .Bind(3, int64_t{stored.state()})
      .BindBlob(4, bytes)
      .Bind(5, now)
      .Bind(6, space);
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<v1::Job> SqliteModelStore::GetJob(std::string_view space, std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  return LoadJobLocked(space, id);
}

StatusOr<Page<v1::Job>> SqliteModelStore::ListJobs(std::string_view space,
                                                   std::string_view category,
                                                   const PageRequest& page) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> before,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      category.empty() ? "SELECT id, job, namespace, seq FROM jobs WHERE namespace = ?3"
                         " AND seq < ?1 ORDER BY seq DESC LIMIT ?2"
                       : "SELECT id, job, namespace, seq FROM jobs WHERE namespace = ?3"
                         " AND category = ?4 AND seq < ?1 ORDER BY seq DESC LIMIT ?2");
  query.Bind(1, before.value_or(std::numeric_limits<int64_t>::max()))
      .Bind(2, int64_t{size} + 1)
      .Bind(3, space);
  if (!category.empty()) query.Bind(4, category);
  return ReadPage<v1::Job>(query, size, ReadJob, [](const Statement& row) {
    return EncodePageToken(kListing, row.Int(3));
  });
}

StatusOr<int64_t> SqliteModelStore::CountUnfinishedJobs(std::string_view space) {
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      space.empty() ? "SELECT COUNT(*) FROM jobs WHERE state IN (?1, ?2)"
                    : "SELECT COUNT(*) FROM jobs WHERE state IN (?1, ?2) AND namespace = ?3");
  query.Bind(1, int64_t{v1::JOB_STATE_QUEUED}).Bind(2, int64_t{v1::JOB_STATE_RUNNING});
  if (!space.empty()) query.Bind(3, space);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  return found ? query.Int(0) : 0;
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
        "SELECT j.id, j.job, j.namespace FROM jobs j"
        " LEFT JOIN job_turns t ON t.namespace = j.namespace"
        " WHERE j.state = ?1 OR (j.state = ?2 AND j.lease_until_us <= ?3)"
        " ORDER BY COALESCE(t.last_claim_us, 0), j.seq LIMIT 1");
    query.Bind(1, int64_t{v1::JOB_STATE_QUEUED})
        .Bind(2, int64_t{v1::JOB_STATE_RUNNING})
        .Bind(3, now);
    SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
    if (!found) return std::optional<v1::Job>();
    SIGHTLINE_ASSIGN_OR_RETURN(job, ReadJob(query));
  }
  {
    Statement turn = db_->Prepare(
        "INSERT INTO job_turns (namespace, last_claim_us) VALUES (?1, ?2)"
        " ON CONFLICT (namespace) DO UPDATE SET last_claim_us = excluded.last_claim_us");
    turn.Bind(1, job.namespace_()).Bind(2, now);
    SIGHTLINE_RETURN_IF_ERROR(turn.Run());
  }
  MarkClaimed(job, now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(job, worker, now + lease_us, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return std::optional<v1::Job>(std::move(job));
}

Status SqliteModelStore::UpdateJob(std::string_view worker, const v1::Job& job,
                                   std::chrono::seconds lease) {
  SIGHTLINE_RETURN_IF_ERROR(CheckUpdateState(job));
  SIGHTLINE_ASSIGN_OR_RETURN(const int64_t lease_us, LeaseMicros(lease));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job stored, LoadHeldJobLocked(worker, job.id()));
  const int64_t now = NowMicros();
  ApplyUpdate(stored, job, now);
  // A failed job is let go of; a running one keeps its worker, lease extended.
  SIGHTLINE_RETURN_IF_ERROR(
      WriteJobLocked(stored, IsFinished(stored.state()) ? "" : worker, now + lease_us, now));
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
  // The model goes where the job was asked for, whoever runs it.
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SceneModel written,
                             InsertModelLocked(stored.namespace_(), std::move(to_store)));
  const int64_t now = NowMicros();
  MarkSucceeded(stored, job, written, now);
  SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(stored, "", 0, now));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return written;
}

StatusOr<v1::Job> SqliteModelStore::CancelJob(std::string_view space, std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(v1::Job job, LoadJobLocked(space, id));
  if (IsFinished(job.state())) return job;
  const int64_t now = NowMicros();
  MarkCancelled(job, now);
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
    Statement query =
        db_->Prepare("SELECT id, job, namespace FROM jobs WHERE state = ?1 AND worker = ?2");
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
    MarkQueued(job);
    SIGHTLINE_RETURN_IF_ERROR(WriteJobLocked(job, "", 0, now));
  }
  return txn.Commit();
}

}  // namespace sightline::storage::sqlite
