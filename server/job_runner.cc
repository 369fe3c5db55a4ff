#include "server/job_runner.h"

#include <google/protobuf/util/time_util.h>
#include <grpcpp/support/status.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "convert/proto_conversion.h"
#include "convert/request_conversion.h"
#include "core/learner.h"
#include "storage/model_rules.h"

namespace sightline::server {
namespace {

using google::protobuf::util::TimeUtil;

int LearnErrorCode(const std::string& field) {
  // A category that cannot be learned as it is (too few snapshots or
  // objects) is a precondition; a bad relation or centre is a bad argument.
  return field == "snapshots" ? grpc::StatusCode::FAILED_PRECONDITION
                              : grpc::StatusCode::INVALID_ARGUMENT;
}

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
  Notify();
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
  struct Finished {
    std::atomic<int>& running;
    ~Finished() { --running; }
  } finished{running_};
  if (!Progress(job, "loading", 0.05, "reading demonstrations")) return;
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
  if (!Progress(job, "learning", 0.2,
                std::to_string(snapshots.size()) + " snapshots from " +
                    std::to_string(demos->size()) + " demonstration(s)")) {
    return;
  }
  core::LearnOptions options =
      convert::ToLearnOptions(job.request(), std::move(symmetries), options_.selection_threads);
  // Topology selection reports often; the store hears of it at most twice a
  // second. A step that reports nothing (a fixed topology of a large
  // category) may take longer than the lease, so a heartbeat renews it too;
  // otherwise another replica would take the job over and the two would
  // steal it from each other forever. `job` is shared between them.
  std::mutex job_mutex;
  std::condition_variable learned_cv;
  bool learning = true;
  std::thread heartbeat([&] {
    std::unique_lock lock(job_mutex);
    const auto interval = std::chrono::milliseconds(options_.lease) / 3;
    while (!learned_cv.wait_for(lock, interval, [&] { return !learning; })) {
      if (auto status = store_.UpdateJob(options_.worker_id, job, options_.lease); !status.ok()) {
        log_.Warn("job.heartbeat_failed", {{"job", job.id()}, {"error", status.message()}});
      }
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
  if (learned.summary.termination == "cancelled") {
    // Cancelled by a user (the job row says so already) or stopped by
    // shutdown (Stop() puts it back in the queue): nothing to write.
    log_.Info("job.stopped", {{"job", job.id()}, {"stopping", stopping_.load()}});
    return;
  }
  if (!learned.ok()) {
    return Fail(job, LearnErrorCode(learned.error().field),
                learned.error().field + ": " + learned.error().message);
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
