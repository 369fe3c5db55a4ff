#include "storage/job_rules.h"

#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage {
namespace {

// A week is beyond any sensible renewal interval.
constexpr std::chrono::seconds kMaxLease = std::chrono::hours(24 * 7);

}  // namespace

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

bool IsFinished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

Status JobNotFound(std::string_view id) { return NotFound("job", id); }

StatusOr<v1::Job> ParseJob(std::string_view id, const std::string& bytes) {
  return ParseRecord<v1::Job>("job", id, bytes);
}

StatusOr<v1::Job> NewJob(const v1::Job& job, int64_t now_us) {
  v1::Job stored;
  stored.set_category(job.category().empty() ? job.request().category() : job.category());
  *stored.mutable_request() = job.request();
  stored.set_state(v1::JOB_STATE_QUEUED);
  SIGHTLINE_ASSIGN_OR_RETURN(*stored.mutable_id(), NewId("job-"));
  *stored.mutable_created_at() = MicrosToTimestamp(now_us);
  return stored;
}

Status CheckHeldBy(const v1::Job& job, std::string_view holder, std::string_view worker) {
  if (job.state() == v1::JOB_STATE_RUNNING && holder == worker) return Status::Ok();
  return Status(Code::kFailedPrecondition,
                "job " + job.id() + " is not held by worker '" + std::string(worker) + "' (state " +
                    v1::JobState_Name(job.state()) +
                    (holder.empty() ? "" : ", held by '" + std::string(holder) + "'") + ")");
}

void MarkClaimed(v1::Job& job, int64_t now_us) {
  job.set_state(v1::JOB_STATE_RUNNING);
  job.clear_progress();
  *job.mutable_started_at() = MicrosToTimestamp(now_us);
}

Status CheckUpdateState(const v1::Job& update) {
  if (update.state() == v1::JOB_STATE_RUNNING || update.state() == v1::JOB_STATE_FAILED) {
    return Status::Ok();
  }
  return Status(Code::kInvalidArgument, "job.state: UpdateJob writes RUNNING or FAILED, got " +
                                            v1::JobState_Name(update.state()) +
                                            " (CompleteJob finishes a job)");
}

void ApplyUpdate(v1::Job& stored, const v1::Job& update, int64_t now_us) {
  *stored.mutable_progress() = update.progress();
  if (update.state() != v1::JOB_STATE_FAILED) return;
  stored.set_state(v1::JOB_STATE_FAILED);
  stored.set_error_code(update.error_code());
  stored.set_error_message(update.error_message());
  *stored.mutable_finished_at() = MicrosToTimestamp(now_us);
}

void MarkSucceeded(v1::Job& stored, const v1::Job& reported, const v1::SceneModel& written,
                   int64_t now_us) {
  stored.set_state(v1::JOB_STATE_SUCCEEDED);
  stored.set_model_version(written.version());
  *stored.mutable_progress() = reported.progress();
  *stored.mutable_summary() = reported.has_summary() ? reported.summary() : written.summary();
  *stored.mutable_finished_at() = MicrosToTimestamp(now_us);
}

void MarkCancelled(v1::Job& job, int64_t now_us) {
  job.set_state(v1::JOB_STATE_CANCELLED);
  *job.mutable_finished_at() = MicrosToTimestamp(now_us);
}

void MarkQueued(v1::Job& job) {
  job.set_state(v1::JOB_STATE_QUEUED);
  job.clear_progress();
  job.clear_started_at();
}

}  // namespace sightline::storage
