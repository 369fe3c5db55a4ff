// The whole CLI against in-process fake services: what it sends, what it
// prints, and its exit codes. The real server is tested end to end elsewhere.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clients/sightline/commands.h"
#include "clients/sightline/upload.h"
#include "formats/demonstration_file.h"
#include "sightline/v1/demonstration.grpc.pb.h"
#include "sightline/v1/model.grpc.pb.h"
#include "sightline/v1/recognition.grpc.pb.h"

namespace sightline::cli {
namespace {

const std::string kExamplesDir = SIGHTLINE_EXAMPLES_DIR;

class FakeDemonstrations final : public v1::DemonstrationService::Service {
 public:
  grpc::Status UploadDemonstration(grpc::ServerContext*,
                                   grpc::ServerReader<v1::UploadDemonstrationRequest>* reader,
                                   v1::Demonstration* response) override {
    std::vector<v1::UploadDemonstrationRequest> stream;
    v1::UploadDemonstrationRequest message;
    while (reader->Read(&message)) stream.push_back(message);
    std::lock_guard lock(mutex_);
    streams.push_back(stream);
    if (stream.empty() || !stream[0].has_header()) {
      return {grpc::StatusCode::INVALID_ARGUMENT, "header: missing"};
    }
    const v1::DemonstrationHeader& header = stream[0].header();
    if (auto it = by_key_.find(header.idempotency_key()); it != by_key_.end()) {
      *response = it->second;
      return grpc::Status::OK;
    }
    response->set_id("demo-" + std::to_string(by_key_.size() + 1));
    response->set_category(header.category());
    response->set_idempotency_key(header.idempotency_key());
    for (std::size_t i = 1; i < stream.size(); ++i) {
      response->set_snapshot_count(response->snapshot_count() + stream[i].batch().snapshots_size());
    }
    by_key_[header.idempotency_key()] = *response;
    return grpc::Status::OK;
  }

  // Three demonstrations, one per page.
  grpc::Status ListDemonstrations(grpc::ServerContext*,
                                  const v1::ListDemonstrationsRequest* request,
                                  v1::ListDemonstrationsResponse* response) override {
    const int page = request->page_token().empty() ? 0 : std::stoi(request->page_token());
    auto* demonstration = response->add_demonstrations();
    demonstration->set_id("demo-p" + std::to_string(page));
    demonstration->set_category(request->category());
    if (page < 2) response->set_next_page_token(std::to_string(page + 1));
    return grpc::Status::OK;
  }

  grpc::Status GetDemonstration(grpc::ServerContext*, const v1::GetDemonstrationRequest* request,
                                v1::Demonstration*) override {
    return {grpc::StatusCode::NOT_FOUND, "no demonstration \"" + request->id() + "\""};
  }

  std::vector<std::vector<v1::UploadDemonstrationRequest>> streams;

 private:
  std::mutex mutex_;
  std::map<std::string, v1::Demonstration> by_key_;
};

// Learning "empty" is rejected, "broken" fails, anything else succeeds as
// version 2 after one progress update.
class FakeModels final : public v1::ModelService::Service {
 public:
  grpc::Status Learn(grpc::ServerContext*, const v1::LearnRequest* request, v1::Job* job) override {
    if (request->category() == "empty") {
      return {grpc::StatusCode::FAILED_PRECONDITION, "no demonstrations of \"empty\""};
    }
    learned = *request;
    job->set_id("job-1");
    job->set_category(request->category());
    job->set_state(v1::JOB_STATE_QUEUED);
    return grpc::Status::OK;
  }

  grpc::Status WatchJob(grpc::ServerContext*, const v1::WatchJobRequest* request,
                        grpc::ServerWriter<v1::Job>* writer) override {
    v1::Job job;
    job.set_id(request->id());
    job.set_category(learned.category());
    job.set_state(v1::JOB_STATE_RUNNING);
    job.mutable_progress()->set_stage("learning");
    job.mutable_progress()->set_fraction(0.5);
    writer->Write(job);
    if (learned.category() == "broken") {
      job.set_state(v1::JOB_STATE_FAILED);
      job.set_error_code(static_cast<int>(grpc::StatusCode::INTERNAL));
      job.set_error_message("boom");
    } else {
      job.set_state(v1::JOB_STATE_SUCCEEDED);
      job.set_model_version(2);
      job.mutable_progress()->set_fraction(1);
      job.mutable_summary()->set_strategy(learned.strategy());
      job.mutable_summary()->set_snapshot_count(60);
    }
    writer->Write(job);
    return grpc::Status::OK;
  }

  v1::LearnRequest learned;
};

class FakeRecognition final : public v1::RecognitionService::Service {
 public:
  grpc::Status Recognize(grpc::ServerContext*, const v1::RecognizeRequest* request,
                         v1::RecognizeResponse* response) override {
    received = *request;
    auto* instance = response->add_instances();
    instance->set_category("breakfast_setting");
    instance->set_model_version(2);
    instance->set_confidence(1);
    for (int i = 0; i < request->objects_size(); ++i) {
      auto* match = instance->add_matched_objects();
      match->mutable_model_object()->set_type(request->objects(i).type());
      match->set_input_index(i);
    }
    return grpc::Status::OK;
  }

  v1::RecognizeRequest received;
};

struct Result {
  int exit_code;
  std::string out;
  std::string err;
};

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&demonstrations_);
    builder.RegisterService(&models_);
    builder.RegisterService(&recognition_);
    server_ = builder.BuildAndStart();
    ASSERT_TRUE(server_ && port > 0);
    address_ = "127.0.0.1:" + std::to_string(port);
  }
  void TearDown() override { server_->Shutdown(); }

  // Runs the CLI against the fake server with its stdout and stderr captured.
  Result Run(std::vector<std::string> args) {
    args.insert(args.begin(), {"sightline", "--server", address_});
    std::vector<const char*> argv;
    for (const auto& arg : args) argv.push_back(arg.c_str());
    std::ostringstream out, err;
    auto* old_out = std::cout.rdbuf(out.rdbuf());
    auto* old_err = std::cerr.rdbuf(err.rdbuf());
    const int exit_code = RunSightline(static_cast<int>(argv.size()), argv.data());
    std::cout.rdbuf(old_out);
    std::cerr.rdbuf(old_err);
    return {exit_code, out.str(), err.str()};
  }

  FakeDemonstrations demonstrations_;
  FakeModels models_;
  FakeRecognition recognition_;
  std::unique_ptr<grpc::Server> server_;
  std::string address_;
};

TEST_F(CliTest, UploadStreamsOneDemonstrationPerCategoryAndRepeatingIsANoOp) {
  const std::string file = kExamplesDir + "/breakfast.json";
  const Result first = Run({"upload", file});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(first.out,
            "demo-1  breakfast_setting  60 snapshots, 0 objects\n"
            "demo-2  coffee_corner  60 snapshots, 0 objects\n");

  ASSERT_EQ(demonstrations_.streams.size(), 2u);
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto scenes = formats::ParseDemonstrationJson(text);
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& stream = demonstrations_.streams[s];
    ASSERT_EQ(stream.size(), 2u);  // header + one batch of 60
    EXPECT_EQ(stream[0].header().category(), scenes[s].header.category());
    EXPECT_EQ(stream[0].header().idempotency_key(), DefaultIdempotencyKey(scenes[s]));
    EXPECT_EQ(stream[0].header().object_types_size(), scenes[s].header.object_types_size());
    EXPECT_EQ(stream[1].batch().snapshots_size(), 60);
  }

  // Flags may follow the command; the same file again is the same demonstrations.
  const Result again = Run({"upload", file, "--json"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const auto json = nlohmann::json::parse(again.out);
  ASSERT_EQ(json["demonstrations"].size(), 2u);
  EXPECT_EQ(json["demonstrations"][0]["id"], "demo-1");
  EXPECT_EQ(json["demonstrations"][1]["id"], "demo-2");
}

TEST_F(CliTest, MalformedInputIsAUsageErrorNamingTheFile) {
  const Result result = Run({"upload", kExamplesDir + "/queries/breakfast_complete.json"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err.rfind("sightline: upload: INVALID_INPUT: " + kExamplesDir +
                                 "/queries/breakfast_complete.json: ",
                             0),
            0u)
      << result.err;
  EXPECT_TRUE(demonstrations_.streams.empty());
}

TEST_F(CliTest, DemosReadsEveryPage) {
  const Result result = Run({"--json", "demos", "--category", "c"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto json = nlohmann::json::parse(result.out);
  ASSERT_EQ(json["demonstrations"].size(), 3u);
  EXPECT_EQ(json["demonstrations"][2]["id"], "demo-p2");
  EXPECT_EQ(json["nextPageToken"], "");
}

TEST_F(CliTest, NotFoundExitsThreeWithTheServerMessage) {
  const Result human = Run({"demo", "demo-x"});
  EXPECT_EQ(human.exit_code, 3);
  EXPECT_EQ(human.err, "sightline: demo: NOT_FOUND: no demonstration \"demo-x\"\n");
  EXPECT_EQ(human.out, "");

  const Result json = Run({"--json", "demo", "demo-x"});
  EXPECT_EQ(json.exit_code, 3);
  const auto document = nlohmann::json::parse(json.out);
  EXPECT_EQ(document["error"]["code"], "NOT_FOUND");
  EXPECT_EQ(document["error"]["message"], "no demonstration \"demo-x\"");
}

TEST_F(CliTest, LearnSendsTheTopologyAndWaitsForTheJob) {
  const Result result =
      Run({"learn", "breakfast_setting", "--topology", "Cup#1:Plate#1,Plate#1:Knife#1",
           "--bin-size", "0.05", "--max-angle", "20"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(models_.learned.strategy(), v1::TOPOLOGY_STRATEGY_EXPLICIT);
  ASSERT_EQ(models_.learned.relations_size(), 2);
  EXPECT_EQ(models_.learned.relations(1).b().type(), "Knife");
  EXPECT_EQ(models_.learned.parameters().bin_size(), 0.05);
  EXPECT_EQ(models_.learned.parameters().max_angle_deg(), 20);
  EXPECT_EQ(result.out.rfind(
                "learned breakfast_setting version 2 (job-1)\n  strategy         explicit\n", 0),
            0u)
      << result.out;
  EXPECT_NE(result.err.find("learning    [##########----------]  50%"), std::string::npos)
      << result.err;
}

TEST_F(CliTest, LearnNoWaitPrintsTheStartedJob) {
  const Result result =
      Run({"--json", "learn", "breakfast_setting", "--topology", "star", "--no-wait"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto job = nlohmann::json::parse(result.out);
  EXPECT_EQ(job["id"], "job-1");
  EXPECT_EQ(job["state"], "JOB_STATE_QUEUED");
  EXPECT_EQ(models_.learned.strategy(), v1::TOPOLOGY_STRATEGY_STAR);
}

TEST_F(CliTest, FailedJobExitsSixAndRejectedLearnExitsFour) {
  const Result failed = Run({"--json", "learn", "broken"});
  EXPECT_EQ(failed.exit_code, 6);
  EXPECT_NE(failed.err.find("sightline: learn: INTERNAL: job job-1 failed: boom\n"),
            std::string::npos)
      << failed.err;
  // With --json the final Job is the document, not an error.
  EXPECT_EQ(nlohmann::json::parse(failed.out)["state"], "JOB_STATE_FAILED");

  const Result rejected = Run({"learn", "empty"});
  EXPECT_EQ(rejected.exit_code, 4);
  EXPECT_EQ(rejected.err,
            "sightline: learn: FAILED_PRECONDITION: no demonstrations of \"empty\"\n");
}

TEST_F(CliTest, RecognizeSendsTheFileObjectsAndOptions) {
  const Result result = Run({"recognize", kExamplesDir + "/queries/breakfast_partial.json",
                             "--category", "breakfast_setting", "--category", "coffee_corner",
                             "--min-confidence", "0.5", "--max-instances", "-1"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_EQ(recognition_.received.objects_size(), 4);
  ASSERT_EQ(recognition_.received.categories_size(), 2);
  EXPECT_EQ(recognition_.received.categories(1), "coffee_corner");
  EXPECT_EQ(recognition_.received.min_confidence(), 0.5);
  EXPECT_EQ(recognition_.received.max_instances_per_category(), -1);
  EXPECT_EQ(result.out.rfind("breakfast_setting  version 2  confidence 100.0%  coverage 4/4\n", 0),
            0u)
      << result.out;

  // A demonstration file: its first snapshot.
  ASSERT_EQ(Run({"recognize", kExamplesDir + "/breakfast.json"}).exit_code, 0);
  EXPECT_EQ(recognition_.received.objects_size(), 6);
}

TEST_F(CliTest, UnimplementedIsAServerErrorAndNoServerIsUnavailable) {
  const Result unimplemented = Run({"models"});
  EXPECT_EQ(unimplemented.exit_code, 1);
  EXPECT_EQ(unimplemented.err.rfind("sightline: models: UNIMPLEMENTED: ", 0), 0u)
      << unimplemented.err;

  server_->Shutdown();
  const Result unreachable = Run({"--timeout", "2", "model", "breakfast_setting"});
  EXPECT_EQ(unreachable.exit_code, 5);
  EXPECT_NE(unreachable.err.find("sightline: model: UNAVAILABLE: "), std::string::npos)
      << unreachable.err;
}

}  // namespace
}  // namespace sightline::cli
