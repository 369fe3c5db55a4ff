// What survives a server process: models, demonstrations and jobs live in
// the SQLite file. SIGTERM shuts down gracefully (exit 0, open streams told
// to come back, running jobs released); SIGKILL loses nothing but time.

#include <google/protobuf/util/message_differencer.h>
#include <google/protobuf/util/time_util.h>
#include <signal.h>

#include <thread>

#include "tests/integration/integration_fixture.h"

namespace sightline::integration {
namespace {

using google::protobuf::util::MessageDifferencer;
using google::protobuf::util::TimeUtil;

// Learning it takes about a second in its "learning" step (and a few more
// storing the model) in a release build: long enough to signal the server
// while the job runs.
formats::DemonstrationUpload SlowScene() { return SyntheticScene("slow_category", 5000, 20); }

class PersistenceAndShutdown : public ServerTest {
 protected:
  v1::Job StartLearning(const std::string& category) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest request;
    request.set_category(category);
    // The complete topology: these tests are about the job's life, and its
    // one long "learning" step is easy to interrupt.
    request.set_strategy(v1::TOPOLOGY_STRATEGY_COMPLETE);
    v1::Job job;
    const grpc::Status status = models().Learn(&context, request, &job);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return job;
  }

  // Polls until the job is in its learning step (claimed, demonstrations
  // loaded, core::Learn running).
  void WaitUntilLearning(const std::string& job_id) {
    v1::Job job;
    ASSERT_TRUE(PollUntil(
        [&] {
          job = GetJob(job_id);
          return Finished(job.state()) ||
                 (job.state() == v1::JOB_STATE_RUNNING && job.progress().stage() == "learning");
        },
        kJobTimeout, std::chrono::milliseconds(5)));
    ASSERT_EQ(job.state(), v1::JOB_STATE_RUNNING)
        << "the job ended before the test could interrupt it: " << job.ShortDebugString();
  }

  v1::RecognizeResponse RecognizeQuery(const std::string& query) {
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery(query)) *request.add_objects() = object;
    v1::RecognizeResponse response;
    const grpc::Status status = Recognize(request, &response);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return response;
  }

  // Lines of the log that mention the job with this event.
  std::size_t JobEvents(const std::string& event, const std::string& job_id) {
    std::size_t count = 0;
    for (const auto& line : server().LogLines(event))
      count += line.find(job_id) != std::string::npos;
    return count;
  }
};

TEST_F(PersistenceAndShutdown, ModelSurvivesARestartOnTheSameSqliteFileWithTheSameRecognition) {
  UploadExamples();
  const v1::Job job = LearnAndWait("breakfast_setting");
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  const auto demonstrations_before = ListDemonstrations();
  const v1::RecognizeResponse complete_before = RecognizeQuery("breakfast_complete");
  const v1::RecognizeResponse partial_before = RecognizeQuery("breakfast_partial");
  ASSERT_EQ(complete_before.instances_size(), 1);
  ASSERT_GE(complete_before.instances(0).confidence(), 0.99);
  v1::SceneModel model_before;
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetModelRequest request;
    request.set_name("breakfast_setting");
    request.set_view(v1::MODEL_VIEW_FULL);
    ASSERT_TRUE(models().GetModel(&context, request, &model_before).ok());
  }

  const int old_pid = server().pid();
  Seconds took{};
  StopServer(&took);
  // Nothing was in flight. (With this test's idle connection still open,
  // gRPC 1.51 keeps the server until the grace period ends; not longer.)
  EXPECT_LT(took.count(), kShutdownGrace.count() + 3.0);
  StartServer();
  ASSERT_NE(server().pid(), old_pid);
  // Loaded before the server said it serves: the first call is as fast as
  // any later one.
  const auto loaded = server().LogLines("startup.models_loaded");
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_NE(loaded.front().find("\"models\":1"), std::string::npos) << loaded.front();

  // The model, byte for byte.
  v1::SceneModel model_after;
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetModelRequest request;
    request.set_name("breakfast_setting");
    request.set_view(v1::MODEL_VIEW_FULL);
    const grpc::Status status = models().GetModel(&context, request, &model_after);
    ASSERT_TRUE(status.ok()) << StatusText(status);
  }
  EXPECT_EQ(model_after.version(), 1);
  EXPECT_EQ(model_after.sha256(), model_before.sha256());
  EXPECT_TRUE(MessageDifferencer::Equals(model_after, model_before));

  // The same recognition, to the last bit.
  const v1::RecognizeResponse complete_after = RecognizeQuery("breakfast_complete");
  ASSERT_EQ(complete_after.instances_size(), 1);
  EXPECT_EQ(complete_after.instances(0).confidence(), complete_before.instances(0).confidence());
  EXPECT_TRUE(MessageDifferencer::Equals(complete_after, complete_before))
      << complete_after.ShortDebugString() << "\nvs\n"
      << complete_before.ShortDebugString();
  EXPECT_TRUE(MessageDifferencer::Equals(RecognizeQuery("breakfast_partial"), partial_before));

  // Demonstrations and the job are there too, and versions go on from 1.
  const auto demonstrations_after = ListDemonstrations();
  ASSERT_EQ(demonstrations_after.size(), demonstrations_before.size());
  for (std::size_t i = 0; i < demonstrations_after.size(); ++i) {
    EXPECT_TRUE(MessageDifferencer::Equals(demonstrations_after[i], demonstrations_before[i]));
  }
  const v1::Job job_after = GetJob(job.id());
  EXPECT_EQ(job_after.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(job_after.model_version(), 1);
  const v1::Job second = LearnAndWait("breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
  EXPECT_EQ(second.model_version(), 2);
}

// Robots keep their connections open between calls, and a C++ client does
// not read an idle one, so it does not answer the server's goodbye (gRPC's
// GOAWAY and its ping), which gRPC waits about 5 s for: the server must not.
// Here the fixture's channel has called (a learning job watched to its end)
// and is left open.
TEST_F(PersistenceAndShutdown, SigtermWithNoCallUnderWayExitsZeroAtOnceThoughClientsStayConnected) {
  constexpr Seconds kLongGrace{60};
  StopServer();
  StartServer({"--shutdown-grace", std::to_string(static_cast<int>(kLongGrace.count()))});
  UploadExamples();
  EXPECT_EQ(LearnAndWait("breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR).state(),
            v1::JOB_STATE_SUCCEEDED);
  const auto start = std::chrono::steady_clock::now();
  const auto status = server().Terminate(kLongGrace * 2);
  ASSERT_TRUE(status.has_value()) << server().LogText();
  EXPECT_EQ(*status, ExitStatus::Code(0)) << Describe(*status) << server().LogText();
  EXPECT_LT(Seconds(std::chrono::steady_clock::now() - start).count(), 2.5)
      << "nothing was in flight, so nothing should wait for the connected client";
  EXPECT_EQ(server().LogLines("shutdown.done").size(), 1u) << server().LogText();
  StartServer();
}

TEST_F(PersistenceAndShutdown, SigtermWhileAWatchJobStreamIsOpenEndsItWithUnavailableAndExitsZero) {
  UploadOrDie(SlowScene());
  const v1::Job job = StartLearning("slow_category");
  WaitUntilLearning(job.id());

  grpc::ClientContext context;
  SetDeadline(context);
  v1::WatchJobRequest request;
  request.set_id(job.id());
  auto reader = models().WatchJob(&context, request);
  v1::Job update;
  ASSERT_TRUE(reader->Read(&update));  // the current state: the stream is open
  EXPECT_EQ(update.state(), v1::JOB_STATE_RUNNING);

  const auto signalled = std::chrono::steady_clock::now();
  kill(server().pid(), SIGTERM);
  while (reader->Read(&update)) {
  }
  const grpc::Status status = reader->Finish();
  const Seconds watch_ended = std::chrono::steady_clock::now() - signalled;
  // Told to watch again elsewhere, before the grace period runs out.
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << StatusText(status);
  EXPECT_LT(watch_ended.count(), kShutdownGrace.count());

  const auto exited = server().Wait(kExitTimeout);
  ASSERT_TRUE(exited.has_value()) << "still running after SIGTERM; log:\n" << server().LogText();
  EXPECT_EQ(*exited, ExitStatus::Code(0)) << Describe(*exited) << "\n" << server().LogText();
  EXPECT_EQ(server().LogLines("shutdown.done").size(), 1u) << server().LogText();
  StartServer();
}

TEST_F(PersistenceAndShutdown,
       JobQueuedWithNoWaitRightBeforeSigtermIsFinishedByTheRestartedServer) {
  UploadExamples();
  const CliResult queued = Cli({"--json", "learn", "breakfast_setting", "--no-wait"});
  ASSERT_EQ(queued.code(), 0) << queued.err;
  const std::string job_id = nlohmann::json::parse(queued.out).value("id", "");
  ASSERT_FALSE(job_id.empty()) << queued.out;
  StopServer();  // at once: the job is queued, running or (rarely) done

  StartServer();
  const v1::Job job = WatchToEnd(job_id);
  EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  EXPECT_EQ(job.model_version(), 1);
}

TEST_F(PersistenceAndShutdown, JobRunningAtSigtermIsReleasedAndTheRestartedServerFinishesItAtOnce) {
  // A job goes on running during the grace period, and the learning step
  // can be as short as 0.2 s on a fast machine (the writing after it, which
  // a stop does not interrupt, takes longer): without grace the stop lands
  // inside the learning step.
  StopServer();
  StartServer({"--shutdown-grace", "0"});
  UploadOrDie(SlowScene());
  const v1::Job job = StartLearning("slow_category");
  WaitUntilLearning(job.id());
  StopServer();  // lets the learning step end, then puts the job back
  ASSERT_EQ(JobEvents("job.succeeded", job.id()), 0u)
      << "the job finished before the server stopped it; it was not released:\n"
      << server().LogText();

  // Released, not left RUNNING under a lease of the dead process: the new
  // server claims it at once instead of after the 30 s lease.
  const auto restarted = std::chrono::steady_clock::now();
  StartServer();
  EXPECT_TRUE(server().WaitForLog({"\"event\":\"job.started\"", job.id()}, Seconds(20)))
      << server().LogText();
  EXPECT_LT(Seconds(std::chrono::steady_clock::now() - restarted).count(), 20.0);
  const v1::Job done = WatchToEnd(job.id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.ShortDebugString();
  EXPECT_EQ(done.model_version(), 1);
  // The model was written once, by the second server.
  grpc::ClientContext context;
  SetDeadline(context);
  v1::ListModelsRequest request;
  request.set_name("slow_category");
  v1::ListModelsResponse models_listed;
  ASSERT_TRUE(models().ListModels(&context, request, &models_listed).ok());
  EXPECT_EQ(models_listed.models_size(), 1);
}

TEST_F(PersistenceAndShutdown, JobOfAKilledServerIsWatchableAndTakenOverAfterItsLease) {
  // A lease of 10 s instead of the default 30 s: long enough for the middle
  // part below even under the sanitizers, and 20 s less to wait.
  constexpr int kLeaseS = 10;
  StopServer();
  StartServer({"--job-lease", std::to_string(kLeaseS)});
  UploadOrDie(SlowScene());
  const v1::Job job = StartLearning("slow_category");
  WaitUntilLearning(job.id());
  const ExitStatus killed = server().Kill();
  EXPECT_EQ(killed.signal, SIGKILL);

  // A new server sees the job RUNNING under the dead worker's lease and
  // leaves it alone; watching it keeps the stream open...
  StartServer();
  grpc::ClientContext context;
  SetDeadline(context);
  v1::WatchJobRequest request;
  request.set_id(job.id());
  auto reader = models().WatchJob(&context, request);
  v1::Job update;
  ASSERT_TRUE(reader->Read(&update));
  EXPECT_EQ(update.state(), v1::JOB_STATE_RUNNING) << update.ShortDebugString();

  // ... until SIGTERM, which ends it and the server quickly: nothing runs.
  const auto signalled = std::chrono::steady_clock::now();
  kill(server().pid(), SIGTERM);
  while (reader->Read(&update)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  const auto exited = server().Wait(kExitTimeout);
  ASSERT_TRUE(exited.has_value()) << server().LogText();
  EXPECT_EQ(*exited, ExitStatus::Code(0)) << server().LogText();
  EXPECT_LT(Seconds(std::chrono::steady_clock::now() - signalled).count(), kShutdownGrace.count())
      << server().LogText();

  // Once the lease has run out, a server takes the job over and finishes
  // it; the killed worker's half-done run left nothing behind.
  StartServer();
  const v1::Job done = WatchToEnd(job.id(), Seconds(kLeaseS) + kJobTimeout);
  EXPECT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.ShortDebugString();
  EXPECT_EQ(done.model_version(), 1);
  EXPECT_GE(TimeUtil::TimestampToMilliseconds(done.started_at()) -
                TimeUtil::TimestampToMilliseconds(job.created_at()),
            (kLeaseS - 2) * 1000)
      << "taken over before the lease ran out";
}

}  // namespace
}  // namespace sightline::integration
