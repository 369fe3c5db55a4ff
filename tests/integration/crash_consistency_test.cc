// SIGKILL at any moment loses nothing but the write in flight: after a
// crash during an upload or during learning, `sightline admin check` passes
// on the store and every demonstration and model is the old state or the
// new one, never a mix (ModelStore: every write is one transaction).
// Each test kills the server at several moments, since where a kill lands
// (streaming, validating, writing) depends on the machine.

#include <thread>

#include "tests/integration/integration_fixture.h"

namespace sightline::integration {
namespace {

class CrashConsistency : public ServerTest {
 protected:
  // `sightline admin check` on the store, as an operator runs it after a crash.
  void ExpectStoreChecksOut(const std::string& when) {
    const CliResult check = RawCli({"admin", "check", "--store", "sqlite://" + db_path().string()});
    EXPECT_EQ(check.code(), 0) << when << ": " << check.err;
    EXPECT_NE(check.out.find("is consistent"), std::string::npos) << when << ": " << check.out;
  }

  std::vector<v1::SceneModel> Versions(const std::string& name) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListModelsRequest request;
    request.set_name(name);
    request.set_page_size(1000);
    v1::ListModelsResponse response;
    const grpc::Status status = models().ListModels(&context, request, &response);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    return {response.models().begin(), response.models().end()};
  }

  // The full model reads back: its stored bytes pass their checksum. (A
  // complete topology over 3000 snapshots is ~35 MB, beyond gRPC's default
  // 4 MB a client receives.)
  void ExpectWholeModel(const std::string& name, int64_t version) {
    grpc::ChannelArguments arguments;
    arguments.SetMaxReceiveMessageSize(-1);
    auto stub = v1::ModelService::NewStub(grpc::CreateCustomChannel(
        server().address(), grpc::InsecureChannelCredentials(), arguments));
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetModelRequest request;
    request.set_name(name);
    request.set_version(version);
    request.set_view(v1::MODEL_VIEW_FULL);
    v1::SceneModel model;
    const grpc::Status status = stub->GetModel(&context, request, &model);
    EXPECT_TRUE(status.ok()) << name << " v" << version << ": " << StatusText(status);
  }
};

TEST_F(CrashConsistency, KilledDuringUploadsEachDemonstrationIsWholeOrAbsent) {
  constexpr int kSnapshots = 2000;
  int stored_count = 0;
  for (const int delay_ms : {10, 60, 200, 500, 1200}) {
    const std::string category = "crash_upload_" + std::to_string(delay_ms);
    const auto messages = UploadMessages(SyntheticScene(category, kSnapshots, 20));
    std::thread uploader([&] {
      v1::Demonstration ignored;
      Upload(messages, &ignored);  // UNAVAILABLE once the server is gone, or OK
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    server().Kill();
    uploader.join();
    const std::string when = "killed " + std::to_string(delay_ms) + " ms into an upload";
    ExpectStoreChecksOut(when);

    StartServer();
    const std::vector<v1::Demonstration> stored = ListDemonstrations(category);
    ASSERT_LE(stored.size(), 1u) << when;
    if (stored.empty()) continue;
    ++stored_count;
    EXPECT_EQ(stored[0].snapshot_count(), kSnapshots) << when;
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetDemonstrationRequest request;
    request.set_id(stored[0].id());
    request.set_include_snapshots(true);
    v1::Demonstration whole;
    const grpc::Status status = demos().GetDemonstration(&context, request, &whole);
    ASSERT_TRUE(status.ok()) << when << ": " << StatusText(status);
    EXPECT_EQ(whole.snapshots_size(), kSnapshots) << when;
  }
  RecordProperty("uploads_stored_before_the_kill", stored_count);
  // The server is sound after five crashes: a whole upload goes through.
  EXPECT_EQ(UploadOrDie(SyntheticScene("after_the_crashes", 3, 3)).snapshot_count(), 3);
}

TEST_F(CrashConsistency, KilledDuringLearningTheModelIsOldOrNewAndTheJobFinishesLater) {
  StopServer();
  // A short lease, so a restarted server takes a killed one's job over soon.
  const std::vector<std::string> args = {"--job-lease", "2"};
  StartServer(args);
  UploadOrDie(SyntheticScene("crash_learn", 1500, 20));
  int64_t versions = 0;
  for (const int delay_ms : {0, 100, 400}) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::LearnRequest learn;
    learn.set_category("crash_learn");
    learn.set_strategy(v1::TOPOLOGY_STRATEGY_COMPLETE);
    v1::Job job;
    ASSERT_TRUE(models().Learn(&context, learn, &job).ok());
    ASSERT_TRUE(PollUntil([&] { return GetJob(job.id()).state() != v1::JOB_STATE_QUEUED; },
                          kJobTimeout, std::chrono::milliseconds(2)));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    server().Kill();
    const std::string when = "killed " + std::to_string(delay_ms) + " ms into learning";
    ExpectStoreChecksOut(when);

    StartServer(args);
    const std::vector<v1::SceneModel> before = Versions("crash_learn");
    EXPECT_TRUE(before.size() == static_cast<size_t>(versions) ||
                before.size() == static_cast<size_t>(versions + 1))
        << when << ": " << before.size() << " versions after " << versions;
    for (const v1::SceneModel& model : before) ExpectWholeModel(model.name(), model.version());

    // Finished by the killed server, or taken over once its lease ran out:
    // exactly one new version either way.
    const v1::Job done = WatchToEnd(job.id());
    EXPECT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED) << when << ": " << done.ShortDebugString();
    ++versions;
    const std::vector<v1::SceneModel> after = Versions("crash_learn");
    EXPECT_EQ(after.size(), static_cast<size_t>(versions)) << when;
    for (const v1::SceneModel& model : after) ExpectWholeModel(model.name(), model.version());
  }
  ExpectStoreChecksOut("after the jobs finished");
}

}  // namespace
}  // namespace sightline::integration
