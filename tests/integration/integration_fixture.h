#pragma once
// The fixture of the integration tests: a fresh temp dir and SQLite file per
// test, the real sightlined started on a free port, gRPC stubs to it, and a
// runner for the real `sightline` CLI.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/demonstration_file.h"
#include "sightline/v1/demonstration.grpc.pb.h"
#include "sightline/v1/model.grpc.pb.h"
#include "sightline/v1/recognition.grpc.pb.h"
#include "tests/integration/server_process.h"
#include "tests/support/build_paths.h"

namespace sightline::integration {

const std::filesystem::path kExamplesDir = ::sightline::testing::ExamplesDir();

// The scene categories of the real story_1 demonstrations.
inline const std::vector<std::string> kStory1Categories = {"Gedeck_Ende", "gedeck",
                                                           "Gedeck_Schrank_2", "Spuelkorb_3"};

// Generous bounds: the suite also runs under ASan/UBSan on two cores.
constexpr Seconds kRpcTimeout{60};
constexpr Seconds kJobTimeout{120};
constexpr Seconds kShutdownGrace{5};  // --shutdown-grace given to every server
// SIGTERM to exit: the grace period, plus a running learning step to finish
// and the sanitizers' exit work.
constexpr Seconds kExitTimeout{60};

void SetDeadline(grpc::ClientContext& context, Seconds timeout = kRpcTimeout);

// The example files (examples/README.md).
std::vector<formats::DemonstrationUpload> ExampleDemonstrations();
std::vector<v1::ObjectObservation> ExampleQuery(const std::string& name);  // "breakfast_complete"
std::string ExampleQueryPath(const std::string& name);

v1::ObjectObservation Object(const std::string& type, const std::string& id, double x, double y,
                             double z);
// The header and then batches of at most `batch` snapshots, as the CLI sends them.
std::vector<v1::UploadDemonstrationRequest> UploadMessages(
    const formats::DemonstrationUpload& scene, int batch = 64);
// A category of `snapshots` snapshots of `objects` objects in a fixed
// arrangement with small deterministic variation: learnable, and as large
// as the test needs.
formats::DemonstrationUpload SyntheticScene(const std::string& category, int snapshots,
                                            int objects);

bool Finished(v1::JobState state);

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  // Starts a server on the test's SQLite file (the fixture starts one in
  // SetUp); a running one must be stopped first. `port` 0: a free one; the
  // stopped server's port() restarts it where its clients reconnect.
  void StartServer(std::vector<std::string> extra_args = {}, int port = 0);
  // SIGTERM; expects exit code 0 within kExitTimeout and shutdown.done
  // logged. `took`: how long the server took to exit.
  void StopServer(Seconds* took = nullptr);

  // Drops the fixture's channel and stubs (StartServer makes new ones): a
  // server with no client connected need not wait out its grace period
  // when stopped.
  void Disconnect();

  ServerProcess& server() { return *server_; }
  std::shared_ptr<grpc::Channel> channel() { return channel_; }
  const std::filesystem::path& dir() const { return dir_.path(); }
  const std::filesystem::path& db_path() const { return db_path_; }

  v1::DemonstrationService::Stub& demos() { return *demos_; }
  v1::ModelService::Stub& models() { return *models_; }
  v1::RecognitionService::Stub& recognition() { return *recognition_; }

  // The real CLI against this server (`--server` and `--timeout` prepended).
  CliResult Cli(const std::vector<std::string>& args);
  // The real CLI as given, no flags added.
  CliResult RawCli(const std::vector<std::string>& args);

  grpc::Status Upload(const std::vector<v1::UploadDemonstrationRequest>& messages,
                      v1::Demonstration* stored);
  v1::Demonstration UploadOrDie(const formats::DemonstrationUpload& scene);
  void UploadExamples();  // both categories of examples/breakfast.json
  // Restarts the server on the real object database (`data`: the shared
  // data directory), uploads story_1, learns its four categories as stars
  // (quick) and puts the lab map as environment "lab".
  void PrepareStory1Lab(const std::filesystem::path& data);

  // Learn, then WatchJob to the end. Fails the test if Learn is rejected.
  v1::Job LearnAndWait(const v1::LearnRequest& request);
  v1::Job LearnAndWait(const std::string& category,
                       v1::TopologyStrategy strategy = v1::TOPOLOGY_STRATEGY_UNSPECIFIED);
  // WatchJob until the job ends or the timeout passes; the last Job seen.
  v1::Job WatchToEnd(const std::string& job_id, Seconds timeout = kJobTimeout);
  v1::Job GetJob(const std::string& job_id);

  grpc::Status Recognize(const v1::RecognizeRequest& request, v1::RecognizeResponse* response);
  // Every demonstration of the category (all pages).
  std::vector<v1::Demonstration> ListDemonstrations(const std::string& category = "");

  // The server is alive and answers a good Recognize of breakfast_complete
  // as breakfast_setting with confidence >= 0.99 (needs that model).
  void ExpectGoodRecognizeStillWorks();

 private:
  TempDir dir_;
  std::filesystem::path db_path_;
  std::unique_ptr<ServerProcess> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::DemonstrationService::Stub> demos_;
  std::unique_ptr<v1::ModelService::Stub> models_;
  std::unique_ptr<v1::RecognitionService::Stub> recognition_;
};

// gtest's printer for the statuses in assertions.
std::string StatusText(const grpc::Status& status);

}  // namespace sightline::integration

// Asserts the gRPC code and that the message starts with the field path.
#define EXPECT_RPC_ERROR(status_expr, code_value, field_prefix)                         \
  do {                                                                                  \
    const ::grpc::Status status_ = (status_expr);                                       \
    EXPECT_EQ(status_.error_code(), (code_value))                                       \
        << ::sightline::integration::StatusText(status_);                               \
    EXPECT_TRUE(status_.error_message().starts_with(field_prefix))                      \
        << "message should name " << (field_prefix) << ": " << status_.error_message(); \
  } while (false)
