#include "server/job_runner.h"

#include <google/protobuf/util/time_util.h>
#include <grpcpp/support/status.h>
#include <malloc.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "convert/proto_conversion.h"
#include "convert/request_conversion.h"
#include "core/learner.h"
#include "core/learning_bounds.h"
#include "storage/model_rules.h"

namespace sightline::server {
namespace {

using google::protobuf::util::TimeUtil;

int LearnErrorCode(core::LearnError::Reason reason) {
  switch (reason) {
    case core::LearnError::Reason::kInvalid:
      return grpc::StatusCode::INVALID_ARGUMENT;
    case core::LearnError::Reason::kUnlearnable:
      return grpc::StatusCode::FAILED_PRECONDITION;
    case core::LearnError::Reason::kOverLimit:
      return grpc::StatusCode::RESOURCE_EXHAUSTED;
    case core::LearnError::Reason::kOutOfTime:
      return grpc::StatusCode::DEADLINE_EXCEEDED;
    case core::LearnError::Reason::kCancelled:
      return grpc::StatusCode::CANCELLED;
  }
  return grpc::StatusCode::INTERNAL;
}

// How often a running job asks the store whether it was cancelled elsewhere.
constexpr std::chrono::seconds kCancelPoll{1};

}  // namespace

JobRunner::JobRunner(storage::ModelStore& store, ModelCache& cache, Logger& log, Options options)
    : store_(store), cache_(cache), log_(log), options_(std::move(options)) {}

JobRunner::~JobRunner() { Stop(); }

void JobRunner::Start() {
  for (int i = 0; i < std::max(1, options_.threads); ++i)
    workers_.emplace_back([this] { WorkerLoop(); });
}

void JobRunner::RequestStop() {
  stopping_ = true;
  {
    std::lock_guard lock(running_mutex_);
    for (auto& [id, stop] : running_jobs_) stop.request_stop();
  }
  Notify();
}

void JobRunner::Cancelled(const std::string& id) {
  {
    std::lock_guard lock(running_mutex_);
    if (auto it = running_jobs_.find(id); it != running_jobs_.end()) it->second.request_stop();
  }
  Notify();
}

std::optional<std::string> JobRunner::CheckLoading(const v1::Job& job) {
  if (options_.max_memory_bytes <= 0) return std::nullopt;
  long long snapshots = 0;
  long long objects = 0;
  storage::PageRequest page{.page_size = 1000};
  do {
    auto listed = store_.ListDemonstrations(job.namespace_(), job.category(), page);
    if (!listed.ok()) return std::nullopt;  // loading reports the store's trouble
    for (const v1::Demonstration& demo : listed->items) {
      snapshots += demo.snapshot_count();
      objects = std::max<long long>(objects, demo.object_count());
    }
    page.page_token = listed->next_page_token;
  } while (!page.page_token.empty());
  // Every snapshot may hold every object of the largest demonstration.
  const double bytes = core::LoadingBytes(snapshots, objects);
  if (bytes <= options_.max_memory_bytes) return std::nullopt;
  return "snapshots: reading the " + std::to_string(snapshots) + " snapshots of '" +
         job.category() + "' (up to " + std::to_string(objects) +
         " objects each) would hold about " + core::FormatBytes(bytes) +
         ", over the learning memory limit of " + core::FormatBytes(options_.max_memory_bytes) +
         " (" + options_.memory_flag + "); delete some of its demonstrations";
}

void JobRunner::Stop() {
  RequestStop();
  for (auto& worker : workers_) {
    if (worker.joinable()) worker.join();
  }
  workers_.clear();
  if (auto status = store_.ReleaseJobs(options_.worker_id); !status.ok()) {
    log_.Warn("jobs.release_failed", {{"error", status.message()}});
  }
}

void JobRunner::Notify() {
  {
    std::lock_guard lock(mutex_);
    ++changes_;
  }
  changed_.notify_all();
}

uint64_t JobRunner::WaitForChange(uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return changes_.load() != seen || stopping_.load(); });
  return changes_.load();
}

void JobRunner::WorkerLoop() {
  while (!stopping_) {
    auto claimed = store_.ClaimJob(options_.worker_id, options_.lease);
    if (!claimed.ok()) {
      log_.Warn("jobs.claim_failed", {{"error", claimed.status().message()}});
    } else if (claimed->has_value()) {
      Run(std::move(**claimed));
      continue;
    }
    const uint64_t seen = changes_.load();
    WaitForChange(seen, options_.poll);
  }
}

bool JobRunner::Progress(v1::Job& job, const std::string& stage, double fraction,
                         const std::string& message) {
  if (stopping_) return false;
  job.mutable_progress()->set_stage(stage);
  job.mutable_progress()->set_fraction(fraction);
  job.mutable_progress()->set_message(message);
  const auto status = store_.UpdateJob(options_.worker_id, job, options_.lease);
  Notify();
  if (!status.ok()) {
    log_.Info("job.abandoned", {{"job", job.id()}, {"reason", status.message()}});
    return false;
  }
  return true;
}

void JobRunner::Fail(v1::Job& job, int code, const std::string& message) {
  job.set_state(v1::JOB_STATE_FAILED);
  job.set_error_code(code);
  job.set_error_message(message);
  *job.mutable_finished_at() = TimeUtil::GetCurrentTime();
  if (auto status = store_.UpdateJob(options_.worker_id, job, options_.lease); !status.ok()) {
    log_.Warn("job.fail_not_recorded", {{"job", job.id()}, {"error", status.message()}});
  }
  log_.Warn("job.failed", {{"job", job.id()}, {"category", job.category()}, {"error", message}});
  ++failed_;
  Notify();
}

void JobRunner::Run(v1::Job job) {
  log_.Info("job.started",
            {{"job", job.id()}, {"namespace", job.namespace_()}, {"category", job.category()}});
  ++running_;
  // What the job allocated goes back to the system, not only to the heap.
  struct Finished {
    std::atomic<int>& running;
    ~Finished() {
      --running;
      malloc_trim(0);
    }
  } finished{running_};
  if (!Progress(job, "loading", 0.05, "reading demonstrations")) return;
  if (const auto refusal = CheckLoading(job)) {
    return Fail(job, grpc::StatusCode::RESOURCE_EXHAUSTED, *refusal);
  }
  auto demos = store_.LoadCategory(job.namespace_(), job.category());
  if (!demos.ok()) {
    // The store is unreachable: leave the job to be retried after its lease.
    log_.Warn("job.load_failed", {{"job", job.id()}, {"error", demos.status().message()}});
    return;
  }
  if (demos->empty()) {
    return Fail(job, grpc::StatusCode::FAILED_PRECONDITION,
                "category: no demonstrations of '" + job.category() + "' are stored");
  }
  core::SymmetryTable symmetries = options_.symmetries;
  std::vector<core::Snapshot> snapshots;
  v1::SceneModel model;
  for (const auto& demo : *demos) {
    convert::MergeSymmetries(demo.object_types(), symmetries);
    for (const auto& snapshot : demo.snapshots()) snapshots.push_back(convert::ToCore(snapshot));
    model.add_demonstration_ids(demo.id());
  }
  const std::string loaded = std::to_string(snapshots.size()) + " snapshots from " +
                             std::to_string(demos->size()) + " demonstration(s)";
  demos->clear();
  demos->shrink_to_fit();
  if (!Progress(job, "learning", 0.2, loaded)) return;
  core::LearnOptions options =
      convert::ToLearnOptions(job.request(), std::move(symmetries), options_.selection_threads);
  options.max_memory_bytes = options_.max_memory_bytes;
  std::stop_source stop;
  {
    std::lock_guard lock(running_mutex_);
    running_jobs_[job.id()] = stop;
  }
  if (stopping_) stop.request_stop();
  options.stop = stop.get_token();
  struct Unregister {
    JobRunner& runner;
    const std::string& id;
    ~Unregister() {
      std::lock_guard lock(runner.running_mutex_);
      runner.running_jobs_.erase(id);
    }
  } unregister{*this, job.id()};
  // Topology selection reports often; the store hears of it at most twice a
  // second. A step that reports nothing (a fixed topology of a large
  // category) may take longer than the lease, so a heartbeat renews it too;
  // otherwise another replica would take the job over and the two would
  // steal it from each other forever. `job` is shared between them.
  std::mutex job_mutex;
  std::condition_variable learned_cv;
  bool learning = true;
  // It also stops learning once the job is no longer this worker's: cancelled
  // on another replica, or taken over.
  std::thread heartbeat([&] {
    std::unique_lock lock(job_mutex);
    const auto renew = std::chrono::duration_cast<std::chrono::milliseconds>(options_.lease) / 3;
    auto renewed = std::chrono::steady_clock::now();
    const auto tick = std::min<std::chrono::milliseconds>(renew, kCancelPoll);
    while (!learned_cv.wait_for(lock, tick, [&] { return !learning; })) {
      storage::Status status;
      if (std::chrono::steady_clock::now() - renewed >= renew) {
        status = store_.UpdateJob(options_.worker_id, job, options_.lease);
        renewed = std::chrono::steady_clock::now();
      } else if (auto current = store_.GetJob(job.namespace_(), job.id()); !current.ok()) {
        status = current.status();
      } else if (current->state() != v1::JOB_STATE_RUNNING) {
        status = storage::Status(storage::Code::kFailedPrecondition, "job is no longer running");
      }
      if (status.ok()) continue;
      log_.Warn("job.heartbeat_failed", {{"job", job.id()}, {"error", status.message()}});
      if (status.code() != storage::Code::kUnavailable) stop.request_stop();
    }
  });
  auto last_report = std::chrono::steady_clock::now();
  std::string last_stage;
  options.observer = [&](const core::SelectionProgress& p) {
    std::lock_guard lock(job_mutex);
    const auto now = std::chrono::steady_clock::now();
    if (p.stage == last_stage && now - last_report < std::chrono::milliseconds(500)) {
      return !stopping_.load();
    }
    last_report = now;
    last_stage = p.stage;
    v1::JobProgress& progress = *job.mutable_progress();
    progress.set_iteration(p.iteration);
    progress.set_best_cost(p.best_cost);
    progress.set_false_positive_rate(p.best_false_positive_rate);
    progress.set_mean_recognition_us(p.best_mean_recognition_us);
    return Progress(job, p.stage, 0.2 + 0.7 * p.fraction,
                    std::to_string(p.evaluations) + " topologies evaluated");
  };
  const core::LearnResult learned = core::Learn(job.category(), snapshots, options);
  {
    std::lock_guard lock(job_mutex);
    learning = false;
  }
  learned_cv.notify_one();
  heartbeat.join();
  if (!learned.ok() && learned.error().reason == core::LearnError::Reason::kCancelled) {
    // Cancelled by a user (the job row says so already) or stopped by
    // shutdown (Stop() puts it back in the queue): nothing to write.
    log_.Info("job.stopped", {{"job", job.id()}, {"stopping", stopping_.load()}});
    return;
  }
  if (!learned.ok()) {
    std::string message = learned.error().field + ": " + learned.error().message;
    if (learned.error().reason == core::LearnError::Reason::kOverLimit)
      message += " (" + options_.memory_flag + ")";
    return Fail(job, LearnErrorCode(learned.error().reason), message);
  }
  if (!Progress(job, "writing", 0.9, learned.summary.BriefReport())) return;

  convert::ToProto(learned.model(), model);
  convert::ToProto(learned.summary, *model.mutable_summary());
  model.set_job_id(job.id());
  // What recognition could not read safely is not written (issue 18: huge
  // inputs once made every relation NaN).
  if (const storage::Status content = storage::CheckModelContent(model); !content.ok()) {
    return Fail(
        job, grpc::StatusCode::INTERNAL,
        "learning produced a model that cannot be stored, nothing written: " + content.message());
  }
  job.set_state(v1::JOB_STATE_SUCCEEDED);
  job.mutable_progress()->set_stage("done");
  job.mutable_progress()->set_fraction(1.0);
  job.mutable_progress()->set_message(learned.summary.BriefReport());
  *job.mutable_summary() = model.summary();
  *job.mutable_finished_at() = TimeUtil::GetCurrentTime();
  auto stored = [&] {
    const ModelCache::WriteGuard writing = cache_.Writing(job.namespace_(), model.name());
    return store_.CompleteJob(options_.worker_id, job, model);
  }();
  if (!stored.ok()) {
    log_.Warn("job.complete_failed", {{"job", job.id()}, {"error", stored.status().message()}});
    Notify();
    return;
  }
  log_.Info("job.succeeded", {{"job", job.id()},
                              {"category", job.category()},
                              {"version", stored->version()},
                              {"summary", learned.summary.BriefReport()}});
  ++succeeded_;
  Notify();
}

}  // namespace sightline::server
