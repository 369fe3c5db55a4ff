// A fleet: several sightlined replicas on one PostgreSQL database, as
// deploy/ runs them. A model learned through one replica is served by every
// other within a second (NOTIFY, with model polling slowed down to 60 s so
// that only the notification can explain it); a job whose replica was
// killed is finished by another, once; a database restart costs the
// requests made while it is down (UNAVAILABLE, fast) and nothing after; a
// SQLite store moved into PostgreSQL (admin export/import) answers alike.

#include <google/protobuf/util/message_differencer.h>
#include <google/protobuf/util/time_util.h>
#include <httplib.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <thread>

#include "sightline/v1/model.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/build_paths.h"
#include "tests/support/postgres_server.h"

namespace sightline::integration {
namespace {

using testing::CliProgram;

using google::protobuf::util::TimeUtil;

struct Replica {
  std::unique_ptr<ServerProcess> process;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::DemonstrationService::Stub> demos;
  std::unique_ptr<v1::ModelService::Stub> models;
  std::unique_ptr<v1::RecognitionService::Stub> recognition;
};

class Fleet : public ::testing::Test {
 protected:
  void SetUp() override {
    SIGHTLINE_REQUIRE_POSTGRES();
    std::string error;
    postgres_ = sightline::testing::PostgresServer::Start(&error);
    ASSERT_NE(postgres_, nullptr) << error;
    url_ = postgres_->CreateDatabase(&error);
    ASSERT_FALSE(url_.empty()) << error;
  }

  void TearDown() override {
    for (auto& replica : replicas_) {
      if (replica.process == nullptr) continue;
      if (::testing::Test::HasFailure()) {
        std::cerr << "---- sightlined log (" << replica.process->pid() << ") ----\n"
                  << replica.process->LogText() << "---- end of log ----\n";
      }
    }
  }

  Replica& StartReplica(const std::string& worker, std::vector<std::string> extra_args = {}) {
    const std::vector<std::string> defaults = {"--shutdown-grace", "2", "--threads",       "4",
                                               "--store-pool",     "4", "--model-refresh", "60"};
    for (size_t i = 0; i < defaults.size(); i += 2) {
      if (std::find(extra_args.begin(), extra_args.end(), defaults[i]) == extra_args.end()) {
        extra_args.insert(extra_args.end(), {defaults[i], defaults[i + 1]});
      }
    }
    extra_args.insert(extra_args.end(), {"--worker-id", worker});
    Replica& replica = replicas_.emplace_back();
    replica.process = std::make_unique<ServerProcess>(ServerProcess::Options{
        .dir = dir_.path(), .db_path = {}, .extra_args = extra_args, .store_url = url_});
    replica.channel =
        grpc::CreateChannel(replica.process->address(), grpc::InsecureChannelCredentials());
    replica.demos = v1::DemonstrationService::NewStub(replica.channel);
    replica.models = v1::ModelService::NewStub(replica.channel);
    replica.recognition = v1::RecognitionService::NewStub(replica.channel);
    return replica;
  }

  static void Upload(Replica& replica, const formats::DemonstrationUpload& scene) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::Demonstration stored;
    auto writer = replica.demos->UploadDemonstration(&context, &stored);
    for (const auto& message : UploadMessages(scene)) ASSERT_TRUE(writer->Write(message));
    writer->WritesDone();
    const grpc::Status status = writer->Finish();
    ASSERT_TRUE(status.ok()) << StatusText(status);
  }

  static v1::Job Learn(Replica& replica, const std::string& category,
                       v1::TopologyStrategy strategy) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest request;
    request.set_category(category);
    request.set_strategy(strategy);
    v1::Job job;
    const grpc::Status status = replica.models->Learn(&context, request, &job);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return job;
  }

  static v1::Job GetJob(Replica& replica, const std::string& id) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetJobRequest request;
    request.set_id(id);
    v1::Job job;
    const grpc::Status status = replica.models->GetJob(&context, request, &job);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return job;
  }

  static v1::Job WaitForJob(Replica& replica, const std::string& id, Seconds timeout) {
    v1::Job job;
    PollUntil(
        [&] {
          job = GetJob(replica, id);
          return Finished(job.state());
        },
        timeout, std::chrono::milliseconds(50));
    return job;
  }

  static grpc::Status Recognize(Replica& replica, const std::string& query,
                                v1::RecognizeResponse* response, Seconds timeout = kRpcTimeout) {
    grpc::ClientContext context;
    SetDeadline(context, timeout);
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery(query)) *request.add_objects() = object;
    return replica.recognition->Recognize(&context, request, response);
  }

  // The model version `replica` recognizes breakfast_complete with; 0 if none.
  static int64_t ServedVersion(Replica& replica) {
    v1::RecognizeResponse response;
    if (!Recognize(replica, "breakfast_complete", &response).ok()) return -1;
    for (const auto& instance : response.instances()) {
      if (instance.category() == "breakfast_setting") return instance.model_version();
    }
    return 0;
  }

  static int CountVersions(Replica& replica, const std::string& name) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListModelsRequest request;
    request.set_name(name);
    v1::ListModelsResponse response;
    const grpc::Status status = replica.models->ListModels(&context, request, &response);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return response.models_size();
  }

  void ServesThroughADatabaseOutage(const std::function<bool()>& outage,
                                    const std::function<bool()>& recovery);

  TempDir dir_;
  std::unique_ptr<sightline::testing::PostgresServer> postgres_;
  std::string url_;
  std::deque<Replica> replicas_;
};

formats::DemonstrationUpload Breakfast() {
  for (auto& scene : ExampleDemonstrations()) {
    if (scene.header.category() == "breakfast_setting") return scene;
  }
  ADD_FAILURE() << "examples/breakfast.json has no breakfast_setting";
  return {};
}

TEST_F(Fleet, UploadedOnOneLearnedOnAnotherServedByAThirdWithinASecond) {
  Replica& a = StartReplica("replica-a");
  Replica& b = StartReplica("replica-b");
  Replica& c = StartReplica("replica-c");
  Upload(a, Breakfast());

  v1::Job first = Learn(b, "breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
  first = WaitForJob(b, first.id(), kJobTimeout);
  ASSERT_EQ(first.state(), v1::JOB_STATE_SUCCEEDED) << first.ShortDebugString();
  ASSERT_TRUE(PollUntil([&] { return ServedVersion(c) == 1; }, Seconds(5)));
  // C now holds version 1 as the newest and would not ask again for 60 s.

  v1::Job second = Learn(b, "breakfast_setting", v1::TOPOLOGY_STRATEGY_COMPLETE);
  second = WaitForJob(b, second.id(), kJobTimeout);
  ASSERT_EQ(second.state(), v1::JOB_STATE_SUCCEEDED) << second.ShortDebugString();
  ASSERT_EQ(second.model_version(), 2);
  const auto stored = std::chrono::system_clock::time_point(
      std::chrono::milliseconds(TimeUtil::TimestampToMilliseconds(second.finished_at())));
  ASSERT_TRUE(
      PollUntil([&] { return ServedVersion(c) == 2; }, Seconds(10), std::chrono::milliseconds(5)));
  const Seconds lag = std::chrono::system_clock::now() - stored;
  // The acceptance bound, measured from the job's own finish time; polling
  // alone would take up to 60 s here.
  EXPECT_LT(lag.count(), 1.0) << "replica C served version 2 only after " << lag.count() << " s";
  EXPECT_EQ(ServedVersion(a), 2);
}

TEST_F(Fleet, AJobWhoseReplicaWasKilledIsFinishedByAnotherIntoExactlyOneVersion) {
  Replica& a = StartReplica("replica-a", {"--job-lease", "3"});
  Upload(a, SyntheticScene("slow_category", 5000, 20));
  const v1::Job job = Learn(a, "slow_category", v1::TOPOLOGY_STRATEGY_COMPLETE);
  v1::Job running;
  ASSERT_TRUE(PollUntil(
      [&] {
        running = GetJob(a, job.id());
        return Finished(running.state()) || (running.state() == v1::JOB_STATE_RUNNING &&
                                             running.progress().stage() == "learning");
      },
      kJobTimeout, std::chrono::milliseconds(5)));
  ASSERT_EQ(running.state(), v1::JOB_STATE_RUNNING) << running.ShortDebugString();
  Replica& b = StartReplica("replica-b", {"--job-lease", "3"});
  Replica& c = StartReplica("replica-c", {"--job-lease", "3"});
  EXPECT_EQ(a.process->Kill().signal, SIGKILL);

  // The survivors start the job over: allow two learning runs under the
  // sanitizers.
  const v1::Job done = WaitForJob(b, job.id(), Seconds(3) + 2 * kJobTimeout);
  EXPECT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << done.ShortDebugString();
  EXPECT_EQ(done.model_version(), 1);
  EXPECT_EQ(CountVersions(c, "slow_category"), 1);
  // Exactly one of the survivors ran it to the end.
  const size_t finished_by_b = b.process->LogLines("job.succeeded").size();
  const size_t finished_by_c = c.process->LogLines("job.succeeded").size();
  EXPECT_EQ(finished_by_b + finished_by_c, 1u);
}

TEST_F(Fleet, ConcurrentLearningOfOneCategoryGivesOrderedVersionsNeverATornModel) {
  Replica& a = StartReplica("replica-a");
  Replica& b = StartReplica("replica-b");
  Upload(a, Breakfast());
  v1::Job from_a, from_b;
  std::thread learn_a([&] { from_a = Learn(a, "breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR); });
  std::thread learn_b(
      [&] { from_b = Learn(b, "breakfast_setting", v1::TOPOLOGY_STRATEGY_COMPLETE); });
  learn_a.join();
  learn_b.join();
  from_a = WaitForJob(a, from_a.id(), kJobTimeout);
  from_b = WaitForJob(b, from_b.id(), kJobTimeout);
  ASSERT_EQ(from_a.state(), v1::JOB_STATE_SUCCEEDED) << from_a.ShortDebugString();
  ASSERT_EQ(from_b.state(), v1::JOB_STATE_SUCCEEDED) << from_b.ShortDebugString();
  EXPECT_EQ(std::set<int64_t>({from_a.model_version(), from_b.model_version()}),
            std::set<int64_t>({1, 2}));
  // Each version is the whole model of its own job: star has one ISM, the
  // complete topology several.
  for (const v1::Job* job : {&from_a, &from_b}) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetModelRequest request;
    request.set_name("breakfast_setting");
    request.set_version(job->model_version());
    v1::SceneModel model;
    ASSERT_TRUE(a.models->GetModel(&context, request, &model).ok());
    EXPECT_EQ(model.job_id(), job->id());
    EXPECT_EQ(model.isms_size() == 1, job == &from_a) << model.ShortDebugString();
  }
}

// Recognize traffic on both replicas from two threads while the database
// goes away (`outage`) and comes back: every call is answered from the
// models in memory, calls that need the store fail fast with UNAVAILABLE,
// /readyz says not ready within a few seconds, and everything works again
// afterwards without a restart of any replica.
void Fleet::ServesThroughADatabaseOutage(const std::function<bool()>& outage,
                                         const std::function<bool()>& recovery) {
  const std::vector<std::string> args = {"--model-refresh", "0.2",        "--store-timeout", "1000",
                                         "--http-listen",   "127.0.0.1:0"};
  Replica& a = StartReplica("replica-a", args);
  Replica& b = StartReplica("replica-b", args);
  Upload(a, Breakfast());
  v1::Job job = Learn(a, "breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
  ASSERT_EQ(WaitForJob(a, job.id(), kJobTimeout).state(), v1::JOB_STATE_SUCCEEDED);
  ASSERT_EQ(ServedVersion(a), 1);
  ASSERT_EQ(ServedVersion(b), 1);

  std::atomic<bool> stop{false}, down{false};
  std::atomic<int> ok_during{0}, failed{0};
  std::vector<std::string> failures;
  std::mutex failures_mutex;
  std::vector<std::thread> clients;
  for (Replica* replica : {&a, &b}) {
    clients.emplace_back([&, replica] {
      while (!stop) {
        v1::RecognizeResponse response;
        const grpc::Status status =
            Recognize(*replica, "breakfast_complete", &response, Seconds(5));
        if (status.ok() && response.instances_size() > 0) {
          if (down) ok_during++;
        } else {
          failed++;
          std::lock_guard lock(failures_mutex);
          failures.push_back(StatusText(status));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  }
  const auto ready = [&](Replica& replica) {
    httplib::Client web("127.0.0.1", replica.process->http_port());
    web.set_read_timeout(std::chrono::seconds(3));
    const auto answer = web.Get("/readyz");
    return answer && answer->status == 200;
  };
  ASSERT_TRUE(ready(a));
  ASSERT_TRUE(outage());
  down = true;
  EXPECT_TRUE(PollUntil([&] { return !ready(a) && !ready(b); }, Seconds(10)))
      << "/readyz still says ready with the database gone";
  {
    grpc::ClientContext context;
    SetDeadline(context, Seconds(20));
    v1::ListModelsRequest request;
    v1::ListModelsResponse response;
    const grpc::Status status = b.models->ListModels(&context, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE) << StatusText(status);
  }
  EXPECT_TRUE(PollUntil([&] { return ok_during > 40; }, Seconds(30)))
      << "Recognize did not keep answering from memory: " << ok_during;
  ASSERT_TRUE(recovery());
  down = false;
  const bool recovered = PollUntil([&] { return ready(a) && ready(b); }, Seconds(30));
  stop = true;
  for (auto& client : clients) client.join();
  EXPECT_TRUE(recovered) << "not ready again 30 s after the database came back";
  EXPECT_EQ(failed.load(), 0) << (failures.empty() ? "" : failures.front());
  EXPECT_TRUE(a.process->running());
  EXPECT_TRUE(b.process->running());
  EXPECT_EQ(CountVersions(b, "breakfast_setting"), 1);
  job = Learn(b, "breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
  EXPECT_EQ(WaitForJob(b, job.id(), kJobTimeout).state(), v1::JOB_STATE_SUCCEEDED);
}

TEST_F(Fleet, ADatabaseRestartIsServedThroughAndNoReplicaNeedsARestart) {
  ServesThroughADatabaseOutage([&] { return postgres_->Stop(); },
                               [&] { return postgres_->StartAgain(); });
}

// Stopped processes keep their sockets open and never answer: without a
// deadline of its own every store call would wait forever.
TEST_F(Fleet, AHungDatabaseIsServedThroughWithinTheStoreTimeout) {
  ServesThroughADatabaseOutage([&] { return postgres_->Pause(); },
                               [&] { return postgres_->Resume(); });
}

TEST_F(Fleet, ASqliteStoreExportedAndImportedIntoPostgresqlRecognizesEveryQueryIdentically) {
  // The single-machine set-up: one server on a SQLite file, both example
  // categories learned, one of them twice (two versions).
  const std::filesystem::path db = dir_.path() / "single.db";
  const std::vector<std::string> queries = {"breakfast_complete",  "breakfast_partial",
                                            "breakfast_rotated",   "breakfast_cluttered",
                                            "breakfast_scrambled", "coffee_and_breakfast"};
  std::vector<v1::RecognizeResponse> before;
  {
    Replica single;
    single.process = std::make_unique<ServerProcess>(ServerProcess::Options{
        .dir = dir_.path(), .db_path = db, .extra_args = {"--shutdown-grace", "2"}});
    single.channel =
        grpc::CreateChannel(single.process->address(), grpc::InsecureChannelCredentials());
    single.demos = v1::DemonstrationService::NewStub(single.channel);
    single.models = v1::ModelService::NewStub(single.channel);
    single.recognition = v1::RecognitionService::NewStub(single.channel);
    for (const auto& scene : ExampleDemonstrations()) Upload(single, scene);
    for (const auto& [category, strategy] :
         std::vector<std::pair<std::string, v1::TopologyStrategy>>{
             {"breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR},
             {"breakfast_setting", v1::TOPOLOGY_STRATEGY_COMPLETE},
             {"coffee_corner", v1::TOPOLOGY_STRATEGY_STAR}}) {
      const v1::Job job = Learn(single, category, strategy);
      ASSERT_EQ(WaitForJob(single, job.id(), kJobTimeout).state(), v1::JOB_STATE_SUCCEEDED);
    }
    for (const auto& query : queries) {
      v1::RecognizeResponse response;
      ASSERT_TRUE(Recognize(single, query, &response).ok()) << query;
      before.push_back(response);
    }
    ASSERT_GT(before[0].instances_size(), 0);
    ASSERT_TRUE(single.process->Terminate(kExitTimeout).has_value());
  }

  const std::string file = (dir_.path() / "store.export").string();
  const std::string sqlite_url = "sqlite://" + db.string();
  const CliResult exported = RunProgram(
      {CliProgram(), "admin", "export", "--store", sqlite_url, "--out", file}, dir_.path());
  ASSERT_EQ(exported.code(), 0) << exported.err;
  EXPECT_NE(exported.out.find("exported 2 demonstrations, 3 model versions"), std::string::npos)
      << exported.out;
  const CliResult imported =
      RunProgram({CliProgram(), "admin", "import", "--store", url_, "--in", file}, dir_.path());
  ASSERT_EQ(imported.code(), 0) << imported.err;
  // Imports never merge: a second one is refused (exit 4) and changes nothing.
  const CliResult again =
      RunProgram({CliProgram(), "admin", "import", "--store", url_, "--in", file}, dir_.path());
  EXPECT_EQ(again.code(), 4) << again.err;
  EXPECT_NE(again.err.find("not empty"), std::string::npos) << again.err;

  Replica& fleet = StartReplica("replica-a");
  for (size_t i = 0; i < queries.size(); ++i) {
    v1::RecognizeResponse response;
    ASSERT_TRUE(Recognize(fleet, queries[i], &response).ok()) << queries[i];
    std::string differences;
    google::protobuf::util::MessageDifferencer differencer;
    differencer.ReportDifferencesToString(&differences);
    EXPECT_TRUE(differencer.Compare(before[i], response)) << queries[i] << ": " << differences;
  }
  // The version numbers came along, so the next one continues after them.
  const v1::Job next = Learn(fleet, "breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
  EXPECT_EQ(WaitForJob(fleet, next.id(), kJobTimeout).model_version(), 3);
}

TEST_F(Fleet, ACutOffExportFileIsRefusedNamingWhereItEndsAndTheStoreStaysEmpty) {
  const std::filesystem::path db = dir_.path() / "single.db";
  {
    ServerProcess single(
        ServerProcess::Options{.dir = dir_.path(), .db_path = db, .extra_args = {}});
    Replica replica;
    replica.channel = grpc::CreateChannel(single.address(), grpc::InsecureChannelCredentials());
    replica.demos = v1::DemonstrationService::NewStub(replica.channel);
    Upload(replica, Breakfast());
    ASSERT_TRUE(single.Terminate(kExitTimeout).has_value());
  }
  const std::string file = (dir_.path() / "store.export").string();
  ASSERT_EQ(RunProgram({CliProgram(), "admin", "export", "--store", "sqlite://" + db.string(),
                        "--out", file},
                       dir_.path())
                .code(),
            0);
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 10);
  const CliResult cut =
      RunProgram({CliProgram(), "admin", "import", "--store", url_, "--in", file}, dir_.path());
  EXPECT_EQ(cut.code(), 1) << cut.err;
  EXPECT_NE(cut.err.find("DATA_LOSS"), std::string::npos) << cut.err;
  EXPECT_NE(cut.err.find("store.export"), std::string::npos) << cut.err;
  // Nothing was written: the store is still empty, so an intact file imports.
  ASSERT_EQ(RunProgram({CliProgram(), "admin", "export", "--store", "sqlite://" + db.string(),
                        "--out", file},
                       dir_.path())
                .code(),
            0);
  const CliResult whole =
      RunProgram({CliProgram(), "admin", "import", "--store", url_, "--in", file}, dir_.path());
  EXPECT_EQ(whole.code(), 0) << whole.err;
}

}  // namespace
}  // namespace sightline::integration
