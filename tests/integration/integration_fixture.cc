#include "tests/integration/integration_fixture.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "formats/occupancy_map_file.h"
#include "sightline/v1/search.grpc.pb.h"
#include "tests/support/build_paths.h"

namespace sightline::integration {

using testing::CliProgram;

void SetDeadline(grpc::ClientContext& context, Seconds timeout) {
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::system_clock::duration>(timeout));
}

std::string StatusText(const grpc::Status& status) {
  return "status " + std::to_string(static_cast<int>(status.error_code())) + ": " +
         status.error_message();
}

std::vector<formats::DemonstrationUpload> ExampleDemonstrations() {
  return formats::ParseDemonstrationJson(ReadFileText(kExamplesDir / "breakfast.json"));
}

std::string ExampleQueryPath(const std::string& name) {
  return (kExamplesDir / "queries" / (name + ".json")).string();
}

std::vector<v1::ObjectObservation> ExampleQuery(const std::string& name) {
  return formats::ParseObjectsJson(ReadFileText(ExampleQueryPath(name)));
}

v1::ObjectObservation Object(const std::string& type, const std::string& id, double x, double y,
                             double z) {
  v1::ObjectObservation object;
  object.set_type(type);
  object.set_id(id);
  object.mutable_pose()->mutable_position()->set_x(x);
  object.mutable_pose()->mutable_position()->set_y(y);
  object.mutable_pose()->mutable_position()->set_z(z);
  object.mutable_pose()->mutable_orientation()->set_w(1);
  return object;
}

std::vector<v1::UploadDemonstrationRequest> UploadMessages(
    const formats::DemonstrationUpload& scene, int batch) {
  std::vector<v1::UploadDemonstrationRequest> messages(1);
  *messages.front().mutable_header() = scene.header;
  for (std::size_t begin = 0; begin < scene.snapshots.size(); begin += batch) {
    auto* part = messages.emplace_back().mutable_batch();
    for (std::size_t i = begin; i < std::min(scene.snapshots.size(), begin + batch); ++i) {
      *part->add_snapshots() = scene.snapshots[i];
    }
  }
  return messages;
}

formats::DemonstrationUpload SyntheticScene(const std::string& category, int snapshots,
                                            int objects) {
  formats::DemonstrationUpload scene;
  scene.header.set_category(category);
  scene.header.set_source("integration test");
  std::mt19937_64 engine(42);
  auto jitter = [&] { return (static_cast<double>(engine() >> 11) * 0x1.0p-53 - 0.5) * 0.01; };
  for (int s = 0; s < snapshots; ++s) {
    v1::Snapshot snapshot;
    for (int o = 0; o < objects; ++o) {
      const double angle = 2 * M_PI * o / objects;
      *snapshot.add_objects() =
          Object("Part" + std::to_string(o), "1", 0.3 * std::cos(angle) + jitter(),
                 0.3 * std::sin(angle) + jitter(), 0.75 + 0.01 * o);
    }
    scene.snapshots.push_back(std::move(snapshot));
  }
  return scene;
}

bool Finished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

void ServerTest::SetUp() {
  db_path_ = dir_.path() / "sightline.db";
  StartServer();
}

void ServerTest::TearDown() {
  // A passing test's server must still be alive (nothing it did crashed
  // it) and must shut down cleanly: exit code 0, which under the sanitizers
  // also means LeakSanitizer found nothing. The client side lets go of its
  // connection first, so the server need not wait out the grace period.
  // A failed test's server is killed by the destructor.
  if (server_ && !::testing::Test::HasFailure()) {
    EXPECT_TRUE(server_->running()) << "the server died during the test; its log:\n"
                                    << server_->LogText();
    Disconnect();
    if (server_->running()) StopServer();
  }
  if (::testing::Test::HasFailure() && server_) {
    std::cerr << "---- sightlined log (" << server_->pid() << ") ----\n"
              << server_->LogText() << "---- end of log ----\n";
  }
  server_.reset();
}

void ServerTest::Disconnect() {
  demos_.reset();
  models_.reset();
  recognition_.reset();
  channel_.reset();
}

void ServerTest::StartServer(std::vector<std::string> extra_args, int port) {
  ASSERT_TRUE(!server_ || !server_->running()) << "stop the running server first";
  if (std::find(extra_args.begin(), extra_args.end(), "--shutdown-grace") == extra_args.end()) {
    extra_args.insert(extra_args.end(),
                      {"--shutdown-grace", std::to_string(kShutdownGrace.count())});
  }
  if (std::find(extra_args.begin(), extra_args.end(), "--threads") == extra_args.end()) {
    extra_args.insert(extra_args.end(), {"--threads", "4"});
  }
  server_ = std::make_unique<ServerProcess>(
      ServerProcess::Options{dir_.path(), db_path_, extra_args, port});
  channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  demos_ = v1::DemonstrationService::NewStub(channel_);
  models_ = v1::ModelService::NewStub(channel_);
  recognition_ = v1::RecognitionService::NewStub(channel_);
}

void ServerTest::StopServer(Seconds* took_out) {
  ASSERT_TRUE(server_);
  const auto start = std::chrono::steady_clock::now();
  const auto status = server_->Terminate(kExitTimeout);
  ASSERT_TRUE(status.has_value()) << "sightlined still running " << kExitTimeout.count()
                                  << " s after SIGTERM; log:\n"
                                  << server_->LogText();
  EXPECT_EQ(*status, ExitStatus::Code(0)) << Describe(*status) << "; log:\n" << server_->LogText();
  EXPECT_EQ(server_->LogLines("shutdown.begin").size(), 1u) << server_->LogText();
  EXPECT_EQ(server_->LogLines("shutdown.done").size(), 1u) << server_->LogText();
  const Seconds took = std::chrono::steady_clock::now() - start;
  if (took_out != nullptr) *took_out = took;
  std::cerr << "[sightlined exited " << took.count() << " s after SIGTERM]\n";
  if (std::getenv("SIGHTLINE_IT_SHOW_LOG") != nullptr) std::cerr << server_->LogText();
}

CliResult ServerTest::Cli(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {CliProgram(), "--server", server_->address(), "--timeout",
                                   std::to_string(static_cast<int>(kJobTimeout.count()))};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProgram(argv, dir_.path(), kJobTimeout + Seconds(30));
}

CliResult ServerTest::RawCli(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {CliProgram()};
  argv.insert(argv.end(), args.begin(), args.end());
  return RunProgram(argv, dir_.path(), kJobTimeout + Seconds(30));
}

grpc::Status ServerTest::Upload(const std::vector<v1::UploadDemonstrationRequest>& messages,
                                v1::Demonstration* stored) {
  grpc::ClientContext context;
  SetDeadline(context);
  auto writer = demos_->UploadDemonstration(&context, stored);
  for (const auto& message : messages) {
    if (!writer->Write(message)) break;
  }
  writer->WritesDone();
  return writer->Finish();
}

v1::Demonstration ServerTest::UploadOrDie(const formats::DemonstrationUpload& scene) {
  v1::Demonstration stored;
  const grpc::Status status = Upload(UploadMessages(scene), &stored);
  EXPECT_TRUE(status.ok()) << StatusText(status);
  return stored;
}

void ServerTest::PrepareStory1Lab(const std::filesystem::path& data) {
  StopServer();
  StartServer({"--object-db", (data / "env" / "object_database.json").string()});
  for (const auto& scene :
       formats::ParseDemonstrationJson(ReadFileText(data / "demonstrations" / "story_1.json")))
    UploadOrDie(scene);
  for (const std::string& category : kStory1Categories) {
    const v1::Job job = LearnAndWait(category, v1::TOPOLOGY_STRATEGY_STAR);
    ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  }
  grpc::ClientContext context;
  SetDeadline(context);
  v1::PutEnvironmentRequest put;
  put.mutable_environment()->set_name("lab");
  *put.mutable_environment()->mutable_map() =
      formats::ParseOccupancyMapJson(ReadFileText(data / "env" / "lab_map.json"));
  v1::Environment stored;
  ASSERT_TRUE(
      v1::EnvironmentService::NewStub(channel())->PutEnvironment(&context, put, &stored).ok());
}

void ServerTest::UploadExamples() {
  for (const auto& scene : ExampleDemonstrations()) {
    const v1::Demonstration stored = UploadOrDie(scene);
    ASSERT_EQ(stored.snapshot_count(), 60) << stored.category();
  }
}

v1::Job ServerTest::GetJob(const std::string& job_id) {
  grpc::ClientContext context;
  SetDeadline(context);
  v1::GetJobRequest request;
  request.set_id(job_id);
  v1::Job job;
  const grpc::Status status = models_->GetJob(&context, request, &job);
  EXPECT_TRUE(status.ok()) << StatusText(status);
  return job;
}

v1::Job ServerTest::WatchToEnd(const std::string& job_id, Seconds timeout) {
  grpc::ClientContext context;
  SetDeadline(context, timeout);
  v1::WatchJobRequest request;
  request.set_id(job_id);
  auto reader = models_->WatchJob(&context, request);
  v1::Job job, update;
  while (reader->Read(&update)) {
    job = update;
    if (Finished(job.state())) break;
  }
  if (Finished(job.state())) {
    context.TryCancel();  // the server ends the stream itself; no need to wait for it
    reader->Finish();
    return job;
  }
  const grpc::Status status = reader->Finish();
  ADD_FAILURE() << "WatchJob " << job_id << " ended before the job did: " << StatusText(status)
                << "; last state " << v1::JobState_Name(job.state());
  return job;
}

v1::Job ServerTest::LearnAndWait(const v1::LearnRequest& request) {
  grpc::ClientContext context;
  SetDeadline(context);
  v1::Job job;
  const grpc::Status status = models_->Learn(&context, request, &job);
  EXPECT_TRUE(status.ok()) << StatusText(status);
  if (!status.ok()) return job;
  return WatchToEnd(job.id());
}

v1::Job ServerTest::LearnAndWait(const std::string& category, v1::TopologyStrategy strategy) {
  v1::LearnRequest request;
  request.set_category(category);
  request.set_strategy(strategy);
  return LearnAndWait(request);
}

grpc::Status ServerTest::Recognize(const v1::RecognizeRequest& request,
                                   v1::RecognizeResponse* response) {
  grpc::ClientContext context;
  SetDeadline(context);
  return recognition_->Recognize(&context, request, response);
}

std::vector<v1::Demonstration> ServerTest::ListDemonstrations(const std::string& category) {
  std::vector<v1::Demonstration> all;
  v1::ListDemonstrationsRequest request;
  request.set_category(category);
  request.set_page_size(1000);
  do {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListDemonstrationsResponse page;
    const grpc::Status status = demos_->ListDemonstrations(&context, request, &page);
    EXPECT_TRUE(status.ok()) << StatusText(status);
    if (!status.ok()) break;
    all.insert(all.end(), page.demonstrations().begin(), page.demonstrations().end());
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  return all;
}

void ServerTest::ExpectGoodRecognizeStillWorks() {
  ASSERT_TRUE(server_->running()) << "sightlined died; log:\n" << server_->LogText();
  v1::RecognizeRequest request;
  for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
  request.add_categories("breakfast_setting");
  v1::RecognizeResponse response;
  const grpc::Status status = Recognize(request, &response);
  ASSERT_TRUE(status.ok()) << "a good Recognize after the bad input failed: " << StatusText(status);
  ASSERT_GE(response.instances_size(), 1);
  EXPECT_EQ(response.instances(0).category(), "breakfast_setting");
  EXPECT_GE(response.instances(0).confidence(), 0.99);
}

}  // namespace sightline::integration
