#include "server/job_runner.h"

#include <google/protobuf/util/time_util.h>
#include <grpcpp/support/status.h>

#include "convert/proto_conversion.h"
#include "core/learner.h"

namespace sightline::server {
namespace {

using google::protobuf::util::TimeUtil;

core::LearnOptions ToLearnOptions(const v1::LearnRequest& request, core::SymmetryTable symmetries) {
  core::LearnOptions options;
  switch (request.strategy()) {
    case v1::TOPOLOGY_STRATEGY_STAR:
      options.strategy = core::TopologyStrategy::kStar;
      break;
    case v1::TOPOLOGY_STRATEGY_EXPLICIT:
      options.strategy = core::TopologyStrategy::kExplicit;
      break;
    default:
      options.strategy = core::TopologyStrategy::kComplete;
      break;
  }
  for (const auto& relation : request.relations()) {
    options.relations.push_back(
        {{relation.a().type(), relation.a().id()}, {relation.b().type(), relation.b().id()}});
  }
  if (request.has_star_center()) {
    options.star_center = core::ObjectKey{request.star_center().type(), request.star_center().id()};
  }
  convert::MergeSymmetries(request.object_types(), symmetries);
  options.symmetries = std::move(symmetries);
  options.parameters = convert::ToCore(request.parameters());
  return options;
}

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

void JobRunner::Stop() {
  stopping_ = true;
  Notify();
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
  Notify();
}

void JobRunner::Run(v1::Job job) {
  log_.Info("job.started", {{"job", job.id()}, {"category", job.category()}});
  if (!Progress(job, "loading", 0.05, "reading demonstrations")) return;
  auto demos = store_.LoadCategory(job.category());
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
  const core::LearnResult learned =
      core::Learn(job.category(), snapshots, ToLearnOptions(job.request(), std::move(symmetries)));
  if (!learned.ok()) {
    return Fail(job, LearnErrorCode(learned.error().field),
                learned.error().field + ": " + learned.error().message);
  }
  if (!Progress(job, "writing", 0.9, learned.summary.BriefReport())) return;

  convert::ToProto(learned.model(), model);
  convert::ToProto(learned.summary, *model.mutable_summary());
  model.mutable_summary()->set_strategy(
      job.request().strategy() == v1::TOPOLOGY_STRATEGY_UNSPECIFIED ? v1::TOPOLOGY_STRATEGY_COMPLETE
                                                                    : job.request().strategy());
  model.set_job_id(job.id());
  job.set_state(v1::JOB_STATE_SUCCEEDED);
  job.mutable_progress()->set_stage("done");
  job.mutable_progress()->set_fraction(1.0);
  job.mutable_progress()->set_message(learned.summary.BriefReport());
  *job.mutable_summary() = model.summary();
  *job.mutable_finished_at() = TimeUtil::GetCurrentTime();
  auto stored = store_.CompleteJob(options_.worker_id, job, model);
  if (!stored.ok()) {
    log_.Warn("job.complete_failed", {{"job", job.id()}, {"error", stored.status().message()}});
    Notify();
    return;
  }
  cache_.Invalidate();
  log_.Info("job.succeeded", {{"job", job.id()},
                              {"category", job.category()},
                              {"version", stored->version()},
                              {"summary", learned.summary.BriefReport()}});
  Notify();
}

}  // namespace sightline::server
