#pragma once
// The life of a learning job, which every backend applies the same way:
// QUEUED -> RUNNING (held by one worker under a lease) -> SUCCEEDED, FAILED
// or CANCELLED, and back to QUEUED when its worker lets go. Backends only
// read and write the rows; what changes in a job, and what is refused with
// which message, is decided here.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "sightline/v1/model.pb.h"
#include "storage/status.h"

namespace sightline::storage {

// The lease in microseconds; INVALID_ARGUMENT outside [0 s, 7 days], which
// keeps now + lease far from int64 overflow.
StatusOr<int64_t> LeaseMicros(std::chrono::seconds lease);

// INVALID_ARGUMENT for an empty worker name.
Status CheckWorker(std::string_view worker);

// SUCCEEDED, FAILED or CANCELLED: no worker holds the job any more.
bool IsFinished(v1::JobState state);

Status JobNotFound(std::string_view id);

// The job stored as `bytes` under `id`; DATA_LOSS if they do not parse.
StatusOr<v1::Job> ParseJob(std::string_view id, const std::string& bytes);

// What CreateJob stores: request and category of `job` (the category falls
// back to request.category), a new id, QUEUED, created at `now_us`.
StatusOr<v1::Job> NewJob(const v1::Job& job, int64_t now_us);

// FAILED_PRECONDITION unless `job` is RUNNING and held by `worker`; `holder`
// is the worker its row names, empty for nobody.
Status CheckHeldBy(const v1::Job& job, std::string_view holder, std::string_view worker);

// ClaimJob's change: RUNNING, started at `now_us`, progress cleared (a job
// taken over from a dead worker starts over).
void MarkClaimed(v1::Job& job, int64_t now_us);

// INVALID_ARGUMENT unless `update` is RUNNING or FAILED: UpdateJob reports
// progress or failure, CompleteJob finishes a job.
Status CheckUpdateState(const v1::Job& update);

// UpdateJob's change of the stored job by a checked `update`: its progress,
// and with FAILED its error, finishing the job at `now_us`.
void ApplyUpdate(v1::Job& stored, const v1::Job& update, int64_t now_us);

// CompleteJob's change: SUCCEEDED with the written model's version, the
// worker's progress and summary (the model's summary if `reported` has none).
void MarkSucceeded(v1::Job& stored, const v1::Job& reported, const v1::SceneModel& written,
                   int64_t now_us);

// CancelJob's change of a job that is not finished.
void MarkCancelled(v1::Job& job, int64_t now_us);

// ReleaseJobs' change: back to how NewJob left it, so the next claim starts
// cleanly.
void MarkQueued(v1::Job& job);

}  // namespace sightline::storage
