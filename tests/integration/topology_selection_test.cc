// Learning jobs that choose their relation topology (strategies OPTIMIZED,
// the default, and HEURISTIC), against the real server: progress through
// WatchJob, the summary in the model, bad options, cancellation and a
// server killed in mid-search.

#include <signal.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "tests/integration/integration_fixture.h"

namespace sightline::integration {
namespace {

// Two groups of objects, each keeping its layout while the groups slide
// independently: some relations are rigid and some vary, so a star accepts
// arrangements the complete topology rejects and the search has work to do.
formats::DemonstrationUpload SlidingGroups(const std::string& category, int snapshots,
                                           int objects) {
  formats::DemonstrationUpload scene;
  scene.header.set_category(category);
  scene.header.set_source("integration test");
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> slide(0.0, 0.6);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  for (int s = 0; s < snapshots; ++s) {
    const double shift[2] = {slide(engine), slide(engine)};
    v1::Snapshot snapshot;
    for (int o = 0; o < objects; ++o) {
      const int group = o % 2;
      *snapshot.add_objects() =
          Object("Part" + std::to_string(o), "1", 0.15 * o + shift[group] + jitter(engine),
                 0.5 * group + jitter(engine), 0.75);
    }
    scene.snapshots.push_back(std::move(snapshot));
  }
  return scene;
}

class TopologySelection : public ServerTest {
 protected:
  v1::Job Start(const v1::LearnRequest& request) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Job job;
    const grpc::Status status = models().Learn(&context, request, &job);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return job;
  }

  grpc::Status TryLearn(const v1::LearnRequest& request) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Job job;
    return models().Learn(&context, request, &job);
  }

  // Polls until the job is in one of `stages` of topology selection.
  void WaitUntilIn(const std::string& job_id, const std::set<std::string>& stages) {
    v1::Job job;
    ASSERT_TRUE(PollUntil(
        [&] {
          job = GetJob(job_id);
          return Finished(job.state()) || stages.count(job.progress().stage()) > 0;
        },
        kJobTimeout, std::chrono::milliseconds(10)));
    ASSERT_EQ(job.state(), v1::JOB_STATE_RUNNING)
        << "the job ended before it could be interrupted: " << job.ShortDebugString();
  }

  v1::SceneModel Newest(const std::string& name) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetModelRequest request;
    request.set_name(name);
    v1::SceneModel model;
    const grpc::Status status = models().GetModel(&context, request, &model);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return model;
  }

  // A model version answers for the category's own demonstrated layout.
  int64_t RecognizedVersion(const formats::DemonstrationUpload& scene) {
    v1::RecognizeRequest request;
    for (const auto& o : scene.snapshots.front().objects()) *request.add_objects() = o;
    v1::RecognizeResponse response;
    const grpc::Status status = Recognize(request, &response);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return response.instances_size() > 0 ? response.instances(0).model_version() : -1;
  }
};

TEST_F(TopologySelection, DefaultLearningSearchesReportsProgressAndStoresTheSummary) {
  UploadExamples();
  v1::LearnRequest request;
  request.set_category("breakfast_setting");
  const v1::Job started = Start(request);

  grpc::ClientContext context;
  SetDeadline(context, kJobTimeout);
  v1::WatchJobRequest watch;
  watch.set_id(started.id());
  auto reader = models().WatchJob(&context, watch);
  v1::Job update;
  bool saw_search = false;
  int max_iteration = 0;
  double last_fraction = 0.0;
  while (reader->Read(&update)) {
    if (update.progress().stage() == "search") {
      saw_search = true;
      max_iteration = std::max(max_iteration, update.progress().iteration());
      // Below 0 is possible: a tree that costs less effort than every star.
      EXPECT_TRUE(std::isfinite(update.progress().best_cost()));
      EXPECT_GE(update.progress().false_positive_rate(), 0.0);
      EXPECT_LE(update.progress().false_positive_rate(), 1.0);
    }
    EXPECT_GE(update.progress().fraction(), last_fraction - 1e-9) << "progress went backwards";
    last_fraction = update.progress().fraction();
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(update.state(), v1::JOB_STATE_SUCCEEDED) << update.ShortDebugString();
  EXPECT_TRUE(saw_search);

  const v1::SceneModel model = Newest("breakfast_setting");
  const v1::LearnSummary& s = model.summary();
  EXPECT_EQ(s.strategy(), v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  EXPECT_EQ(s.optimizer(), v1::OPTIMIZER_HILL_CLIMBING);
  EXPECT_GE(s.false_positive_rate(), 0.0);
  EXPECT_LE(s.false_positive_rate(), 0.05);
  EXPECT_GE(s.false_negative_rate(), 0.0);
  EXPECT_GT(s.mean_recognition_us(), 0.0);
  EXPECT_GT(s.evaluations(), 6) << "at least the stars and the complete topology";
  EXPECT_GT(s.test_invalid(), 0);
  EXPECT_GE(s.iterations(), max_iteration);
  EXPECT_EQ(s.termination(), "converged");
  EXPECT_NE(s.brief_report().find("false positives"), std::string::npos) << s.brief_report();
  EXPECT_EQ(s.relation_count(), model.topology_size());
  EXPECT_GE(model.topology_size(), 5) << "connects all six objects";
  EXPECT_LE(model.topology_size(), 15);
  EXPECT_EQ(update.summary().evaluations(), s.evaluations()) << "the job carries the same summary";
  ExpectGoodRecognizeStillWorks();
}

TEST_F(TopologySelection, SameSeedSameTopologyThroughTheServer) {
  UploadExamples();
  v1::LearnRequest request;
  request.set_category("coffee_corner");
  request.set_strategy(v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  request.set_optimizer(v1::OPTIMIZER_HILL_CLIMBING);
  request.set_seed(3);
  request.set_max_evaluations(30);
  ASSERT_EQ(LearnAndWait(request).state(), v1::JOB_STATE_SUCCEEDED);
  ASSERT_EQ(LearnAndWait(request).state(), v1::JOB_STATE_SUCCEEDED);
  grpc::ClientContext context;
  SetDeadline(context);
  v1::ListModelsRequest list;
  list.set_name("coffee_corner");
  v1::ListModelsResponse versions;
  ASSERT_TRUE(models().ListModels(&context, list, &versions).ok());
  ASSERT_EQ(versions.models_size(), 2);
  EXPECT_EQ(versions.models(0).topology_size(), versions.models(1).topology_size());
  for (int i = 0; i < versions.models(0).topology_size(); ++i) {
    EXPECT_EQ(versions.models(0).topology(i).ShortDebugString(),
              versions.models(1).topology(i).ShortDebugString());
  }
  EXPECT_EQ(versions.models(0).summary().optimizer(), v1::OPTIMIZER_HILL_CLIMBING);
  EXPECT_LE(versions.models(0).summary().evaluations(), 30);
}

TEST_F(TopologySelection, HeuristicLearnsASpanningTreeWithoutMeasuring) {
  UploadExamples();
  const v1::Job job = LearnAndWait("breakfast_setting", v1::TOPOLOGY_STRATEGY_HEURISTIC);
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  const v1::SceneModel model = Newest("breakfast_setting");
  EXPECT_EQ(model.summary().strategy(), v1::TOPOLOGY_STRATEGY_HEURISTIC);
  EXPECT_EQ(model.topology_size(), model.objects_size() - 1);
  EXPECT_EQ(model.summary().false_positive_rate(), -1.0);
  ExpectGoodRecognizeStillWorks();
}

// Tried: a negative and a NaN time budget, a negative evaluation budget,
// negative and infinite weights, an unknown optimizer, and selection options
// with a fixed strategy. Each is INVALID_ARGUMENT naming the field, and no
// job is queued.
TEST_F(TopologySelection, BadSelectionOptionsAreRefusedNamingTheField) {
  UploadExamples();
  auto base = [] {
    v1::LearnRequest r;
    r.set_category("breakfast_setting");
    r.set_strategy(v1::TOPOLOGY_STRATEGY_OPTIMIZED);
    return r;
  };
  struct Case {
    std::function<void(v1::LearnRequest&)> spoil;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](auto& r) { r.set_time_budget_s(-1); }, "time_budget_s: "},
      {[](auto& r) { r.set_time_budget_s(std::nan("")); }, "time_budget_s: "},
      {[](auto& r) { r.set_time_budget_s(1e9); }, "time_budget_s: "},
      {[](auto& r) { r.set_max_evaluations(-5); }, "max_evaluations: "},
      {[](auto& r) { r.set_false_positive_weight(-2); }, "false_positive_weight: "},
      {[](auto& r) { r.set_false_negative_weight(std::nan("")); }, "false_negative_weight: "},
      {[](auto& r) { r.set_runtime_weight(std::numeric_limits<double>::infinity()); },
       "runtime_weight: "},
      {[](auto& r) { r.set_optimizer(static_cast<v1::Optimizer>(99)); }, "optimizer: "},
      {[](auto& r) {
         r.set_strategy(v1::TOPOLOGY_STRATEGY_STAR);
         r.set_seed(4);
       },
       "strategy: "},
  };
  for (const Case& c : cases) {
    v1::LearnRequest request = base();
    c.spoil(request);
    const grpc::Status status = TryLearn(request);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << request.ShortDebugString() << " -> " << StatusText(status);
    EXPECT_TRUE(status.error_message().starts_with(c.field))
        << request.ShortDebugString() << " -> " << status.error_message();
  }
  grpc::ClientContext context;
  SetDeadline(context);
  v1::ListJobsRequest list;
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(models().ListJobs(&context, list, &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 0);
}

TEST_F(TopologySelection, CancelledSearchLeavesThePreviousVersionInPlace) {
  const formats::DemonstrationUpload scene = SlidingGroups("groups", 80, 14);
  UploadOrDie(scene);
  ASSERT_EQ(LearnAndWait("groups", v1::TOPOLOGY_STRATEGY_STAR).state(), v1::JOB_STATE_SUCCEEDED);
  v1::LearnRequest request;
  request.set_category("groups");
  request.set_time_budget_s(600);  // far longer than the test waits
  request.set_max_evaluations(100000);
  const v1::Job job = Start(request);
  WaitUntilIn(job.id(), {"search"});

  grpc::ClientContext context;
  SetDeadline(context);
  v1::CancelJobRequest cancel;
  cancel.set_id(job.id());
  v1::Job cancelled;
  ASSERT_TRUE(models().CancelJob(&context, cancel, &cancelled).ok());
  const v1::Job done = WatchToEnd(job.id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_CANCELLED) << done.ShortDebugString();
  EXPECT_EQ(Newest("groups").version(), 1);
  EXPECT_EQ(RecognizedVersion(scene), 1);
  // The worker is free again: a new job runs.
  EXPECT_EQ(LearnAndWait("groups", v1::TOPOLOGY_STRATEGY_COMPLETE).state(),
            v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(Newest("groups").version(), 2);
}

TEST_F(TopologySelection, ServerKilledMidSearchServesThePreviousModelAndResumesTheJob) {
  StopServer();
  StartServer({"--job-lease", "3"});
  const formats::DemonstrationUpload scene = SlidingGroups("groups", 80, 14);
  UploadOrDie(scene);
  ASSERT_EQ(LearnAndWait("groups", v1::TOPOLOGY_STRATEGY_STAR).state(), v1::JOB_STATE_SUCCEEDED);
  v1::LearnRequest request;
  request.set_category("groups");
  // Long enough for the sanitizers to finish the stages before the search,
  // which the budget does not let a job skip.
  request.set_time_budget_s(15);
  request.set_max_evaluations(100000);
  const v1::Job job = Start(request);
  // Any step of the selection will do.
  WaitUntilIn(job.id(), {"test set", "bounds", "search"});
  EXPECT_EQ(RecognizedVersion(scene), 1);
  EXPECT_EQ(server().Kill().signal, SIGKILL);

  // The restarted server answers with version 1 at once, while the job
  // waits for the dead worker's lease to run out.
  StartServer({"--job-lease", "3"});
  EXPECT_EQ(RecognizedVersion(scene), 1);
  EXPECT_EQ(GetJob(job.id()).state(), v1::JOB_STATE_RUNNING);
  const v1::Job done = WatchToEnd(job.id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.ShortDebugString();
  EXPECT_EQ(done.model_version(), 2);
  EXPECT_EQ(Newest("groups").summary().strategy(), v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  EXPECT_TRUE(PollUntil([&] { return RecognizedVersion(scene) == 2; }, Seconds(10),
                        std::chrono::milliseconds(100)));
}

}  // namespace
}  // namespace sightline::integration
