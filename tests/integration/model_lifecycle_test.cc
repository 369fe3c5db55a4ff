// Model versions over the gRPC API: export and import, validation of
// imported models, and recognition served while new versions are learned.

#include <google/protobuf/util/message_differencer.h>

#include <atomic>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

#include "tests/integration/integration_fixture.h"

// Last: its <resolv.h> defines _res, which breaks Eigen's headers above.
#include <httplib.h>

namespace sightline::integration {
namespace {

using google::protobuf::util::MessageDifferencer;

class ModelLifecycle : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    UploadExamples();
    // Star: the lifecycle, not the topology, is under test here (the default
    // selection takes ten times longer under the sanitizers).
    const v1::Job job = LearnAndWait("breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
    ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  }

  v1::RecognizeResponse RecognizeComplete(int64_t version = 0) {
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
    request.add_categories("breakfast_setting");
    if (version > 0) (*request.mutable_model_versions())["breakfast_setting"] = version;
    v1::RecognizeResponse response;
    const grpc::Status status = Recognize(request, &response);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return response;
  }

  grpc::Status Import(const v1::SceneModel& model, v1::SceneModel* stored) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ImportModelRequest request;
    *request.mutable_model() = model;
    return models().ImportModel(&context, request, stored);
  }

  v1::SceneModel Export(int64_t version = 0) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ExportModelRequest request;
    request.set_name("breakfast_setting");
    request.set_version(version);
    v1::SceneModel model;
    const grpc::Status status = models().ExportModel(&context, request, &model);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return model;
  }
};

TEST_F(ModelLifecycle, ExportedModelImportedAsTheNextVersionRecognizesTheSame) {
  const v1::SceneModel exported = Export();
  ASSERT_EQ(exported.version(), 1);
  ASSERT_GT(exported.isms_size(), 0);
  ASSERT_GT(exported.isms(0).members(0).relations_size(), 0) << "ExportModel gives the full view";

  v1::SceneModel imported;
  const grpc::Status status = Import(exported, &imported);
  ASSERT_TRUE(status.ok()) << StatusText(status);
  EXPECT_EQ(imported.version(), 2);
  EXPECT_EQ(imported.isms(0).members(0).relations_size(), 0) << "ImportModel answers in the basic view";

  const v1::RecognizeResponse v1_response = RecognizeComplete(1);
  const v1::RecognizeResponse v2_response = RecognizeComplete(2);
  ASSERT_EQ(v1_response.instances_size(), 1);
  ASSERT_EQ(v2_response.instances_size(), 1);
  EXPECT_EQ(v2_response.instances(0).model_version(), 2);
  EXPECT_EQ(v2_response.instances(0).confidence(), v1_response.instances(0).confidence());
  v1::RecognizeResponse v1_as_v2 = v1_response;
  v1_as_v2.mutable_instances(0)->set_model_version(2);
  MessageDifferencer differencer;
  // Sub-instances carry the version too; compare everything else.
  differencer.IgnoreField(v1::SceneInstance::descriptor()->FindFieldByName("model_version"));
  EXPECT_TRUE(differencer.Compare(v2_response, v1_response));
  // Unpinned, the newest (imported) version answers.
  EXPECT_EQ(RecognizeComplete().instances(0).model_version(), 2);
}

// A fleet's store holds many sites' models; writing one must not make every
// robot wait while all the others are compiled again.
TEST_F(ModelLifecycle, AWriteForgetsOnlyTheCompiledVersionsOfTheModelWritten) {
  StopServer();
  StartServer({"--http-listen", "127.0.0.1:0"});
  httplib::Client web("127.0.0.1", server().http_port());
  auto compiled = [&] {
    const auto metrics = web.Get("/metrics");
    if (!metrics) return -1;
    const std::string line = "\nsightline_model_cache_models ";
    const size_t at = metrics->body.find(line);
    return at == std::string::npos ? -1 : std::atoi(metrics->body.c_str() + at + line.size());
  };
  ASSERT_EQ(RecognizeComplete().instances_size(), 1);
  EXPECT_EQ(compiled(), 1);

  v1::SceneModel copy = Export();
  copy.set_name("breakfast_copy");
  v1::SceneModel stored;
  ASSERT_TRUE(Import(copy, &stored).ok());
  EXPECT_EQ(compiled(), 1) << "breakfast_setting stays compiled";

  ASSERT_TRUE(Import(Export(), &stored).ok());  // breakfast_setting version 2
  EXPECT_EQ(compiled(), 0);
  EXPECT_EQ(RecognizeComplete().instances(0).model_version(), 2);
  EXPECT_EQ(compiled(), 1);
}

TEST_F(ModelLifecycle, ImportedModelWithIndicesOutsideItIsInvalidArgumentNamingTheField) {
  const v1::SceneModel good = Export();
  struct Case {
    std::string field;
    std::function<void(v1::SceneModel&)> spoil;
  };
  const std::vector<Case> cases = {
      {"model.name: ", [](v1::SceneModel& m) { m.set_name("no spaces"); }},
      {"model.isms: ", [](v1::SceneModel& m) { m.clear_isms(); }},
      {"model.isms[0].reference_object: ", [](v1::SceneModel& m) { m.mutable_isms(0)->set_reference_object(99); }},
      {"model.isms[0].anchor_object: ", [](v1::SceneModel& m) { m.mutable_isms(0)->set_anchor_object(-7); }},
      {"model.isms[0].parent: ", [](v1::SceneModel& m) { m.mutable_isms(0)->set_parent(0); }},
      {"model.isms[0].members[0].object: ",
       [](v1::SceneModel& m) { m.mutable_isms(0)->mutable_members(0)->set_object(-1); }},
      {"model.isms[0].members[0].sub_ism: ",
       [](v1::SceneModel& m) { m.mutable_isms(0)->mutable_members(0)->set_sub_ism(0); }},
      {"model.isms[0].members[0].relations: ",
       [](v1::SceneModel& m) { m.mutable_isms(0)->mutable_members(0)->add_relations(1.0); }},
      {"model.isms[0].members[0].relations: ",
       [](v1::SceneModel& m) {
         m.mutable_isms(0)->mutable_members(0)->set_relations(0, std::numeric_limits<double>::quiet_NaN());
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    v1::SceneModel bad = good;
    c.spoil(bad);
    v1::SceneModel stored;
    EXPECT_RPC_ERROR(Import(bad, &stored), grpc::StatusCode::INVALID_ARGUMENT, c.field);
  }
  // None was stored; the server still recognizes with version 1.
  EXPECT_EQ(Export().version(), 1);
  ExpectGoodRecognizeStillWorks();
}

TEST_F(ModelLifecycle, RecognizeServedConcurrentlyWhileNewVersionsAreLearnedNeverFails) {
  std::atomic<bool> stop{false};
  std::atomic<int> served{0};
  std::vector<std::string> failures;
  std::mutex failures_mutex;
  std::vector<std::thread> clients;
  for (int t = 0; t < 3; ++t) {
    clients.emplace_back([&] {
      int64_t last_version = 0;
      while (!stop) {
        v1::RecognizeRequest request;
        for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
        v1::RecognizeResponse response;
        const grpc::Status status = Recognize(request, &response);
        std::lock_guard lock(failures_mutex);
        if (!status.ok()) {
          failures.push_back(StatusText(status));
        } else if (response.instances_size() < 1 || response.instances(0).confidence() < 0.99) {
          failures.push_back("weak answer: " + response.ShortDebugString());
        } else if (response.instances(0).model_version() < last_version) {
          failures.push_back("version went back from " + std::to_string(last_version));
        } else {
          last_version = response.instances(0).model_version();
          ++served;
        }
      }
    });
  }
  for (const auto strategy : {v1::TOPOLOGY_STRATEGY_STAR, v1::TOPOLOGY_STRATEGY_COMPLETE,
                              v1::TOPOLOGY_STRATEGY_STAR}) {
    const v1::Job job = LearnAndWait("breakfast_setting", strategy);
    EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  }
  // Let the clients see the newest version too (bounded).
  PollUntil([&] { return RecognizeComplete().instances(0).model_version() == 4; }, Seconds(10));
  const int before = served;
  PollUntil([&] { return served > before + 10; }, Seconds(30));
  stop = true;
  for (auto& client : clients) client.join();
  EXPECT_TRUE(failures.empty()) << failures.size() << " failures, first: " << (failures.empty() ? "" : failures.front());
  EXPECT_GT(served.load(), 10);
  EXPECT_EQ(RecognizeComplete().instances(0).model_version(), 4);
}

TEST_F(ModelLifecycle, RecognizeIsServedWhileMoreClientsWatchAJobThanTheServerHasRpcThreads) {
  // A job that stays RUNNING for a while without anything running it: its
  // server was killed mid-learning, and its lease (30 s) has not run out.
  UploadOrDie(SyntheticScene("slow_category", 5000, 20));
  v1::Job job;
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest request;
    request.set_category("slow_category");
    ASSERT_TRUE(models().Learn(&context, request, &job).ok());
  }
  ASSERT_TRUE(PollUntil([&] { return GetJob(job.id()).progress().stage() == "learning"; }, kJobTimeout,
                        std::chrono::milliseconds(5)));
  server().Kill();
  // Two RPC threads: the default on a two-core machine.
  StartServer({"--threads", "2"});

  // Trainers following the job (each `sightline learn` does) ...
  constexpr int kWatchers = 4;
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientReader<v1::Job>>> watchers;
  for (int i = 0; i < kWatchers; ++i) {
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    SetDeadline(*contexts.back());
    v1::WatchJobRequest request;
    request.set_id(job.id());
    watchers.push_back(models().WatchJob(contexts.back().get(), request));
    v1::Job update;
    ASSERT_TRUE(watchers.back()->Read(&update)) << "watcher " << i << ": " << StatusText(watchers.back()->Finish());
    ASSERT_EQ(update.state(), v1::JOB_STATE_RUNNING);
  }
  // ... must not lock the robots out of recognition.
  for (int i = 0; i < 3; ++i) {
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
    v1::RecognizeResponse response;
    const grpc::Status status = Recognize(request, &response);
    EXPECT_TRUE(status.ok()) << "Recognize " << i << " with " << kWatchers << " watchers: " << StatusText(status);
  }
  EXPECT_EQ(GetJob(job.id()).state(), v1::JOB_STATE_RUNNING);
  for (std::size_t i = 0; i < watchers.size(); ++i) {
    contexts[i]->TryCancel();
    watchers[i]->Finish();
  }
}

}  // namespace
}  // namespace sightline::integration
