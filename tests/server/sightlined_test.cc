// The server object and its options, in this test's process: the wiring
// (store, services, listeners, shutdown) without spawning sightlined.
#include "server/sightlined.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "server/server_options.h"
#include "sightline/v1/model.grpc.pb.h"
#include "sightline/v1/recognition.grpc.pb.h"

namespace sightline::server {
namespace {

namespace fs = std::filesystem;

// A temporary directory and a log file in it, removed at the end.
class SightlinedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sightlined_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    log_file_ = std::fopen((dir_ / "log").c_str(), "w+");
    ASSERT_NE(log_file_, nullptr);
    log_ = std::make_unique<Logger>(Logger::Format::kJson, log_file_);
  }
  void TearDown() override {
    log_.reset();
    std::fclose(log_file_);
    fs::remove_all(dir_);
  }

  ServerOptions Options() const {
    ServerOptions options;
    options.listen = "127.0.0.1:0";
    options.store_url = "sqlite://" + (dir_ / "store.db").string();
    options.threads = 2;
    options.selection_threads = 1;
    options.nbv_threads = 1;
    return options;
  }
  std::string LogText() const {
    std::ifstream in(dir_ / "log");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  Logger& log() { return *log_; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
  std::FILE* log_file_ = nullptr;
  std::unique_ptr<Logger> log_;
};

std::optional<int> Parse(std::vector<std::string> args, ServerOptions& options) {
  args.insert(args.begin(), "sightlined");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  return ParseServerOptions(static_cast<int>(argv.size()), argv.data(), options);
}

TEST_F(SightlinedTest, ServesOnAFreePortLogsEveryCallAndShutsDown) {
  Sightlined server(Options(), log());
  ASSERT_EQ(server.Start(), Sightlined::StartError::kNone) << LogText();
  ASSERT_GT(server.port(), 0);
  EXPECT_EQ(server.http_port(), 0);
  EXPECT_FALSE(server.auth()) << "loopback alone: auth auto means off";

  auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(server.port()),
                                     grpc::InsecureChannelCredentials());
  {
    auto models = v1::ModelService::NewStub(channel);
    grpc::ClientContext context;
    v1::ListModelsResponse listed;
    ASSERT_TRUE(models->ListModels(&context, v1::ListModelsRequest(), &listed).ok());
    EXPECT_EQ(listed.models_size(), 0);
    // A bad request is refused naming its field, and logged like any call.
    auto recognition = v1::RecognitionService::NewStub(channel);
    grpc::ClientContext bad_context;
    v1::RecognizeRequest bad;
    bad.add_categories("no_such_model");
    v1::RecognizeResponse response;
    const grpc::Status refused = recognition->Recognize(&bad_context, bad, &response);
    EXPECT_EQ(refused.error_code(), grpc::StatusCode::NOT_FOUND) << refused.error_message();
    EXPECT_TRUE(refused.error_message().starts_with("categories[0]")) << refused.error_message();
  }
  channel.reset();
  server.Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  server.Shutdown(std::chrono::system_clock::now());  // idempotent
  const std::string text = LogText();
  EXPECT_NE(text.find("\"event\":\"startup.serving\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"method\":\"ListModels\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"code\":\"NOT_FOUND\""), std::string::npos) << text;
  EXPECT_EQ(text.find("shutdown.done"), text.rfind("shutdown.done")) << "logged twice: " << text;
  EXPECT_NE(text.find("shutdown.done"), std::string::npos) << text;
}

TEST_F(SightlinedTest, EachStartFailureHasItsExitCodeAndNamesTheCause) {
  {
    ServerOptions options = Options();
    options.tls.cert = (dir() / "missing.pem").string();
    Sightlined server(options, log());
    EXPECT_EQ(server.Start(), Sightlined::StartError::kInvalidConfig);
    EXPECT_NE(LogText().find("--tls-cert needs --tls-key"), std::string::npos) << LogText();
  }
  {
    ServerOptions options = Options();
    options.listen = "0.0.0.0:0";  // no TLS off loopback without --plaintext
    Sightlined server(options, log());
    EXPECT_EQ(server.Start(), Sightlined::StartError::kInvalidConfig);
    EXPECT_NE(LogText().find("startup.plaintext_refused"), std::string::npos) << LogText();
  }
  {
    ServerOptions options = Options();
    options.store_url = "nosuch://store";
    Sightlined server(options, log());
    EXPECT_EQ(server.Start(), Sightlined::StartError::kStoreUnavailable);
    EXPECT_NE(LogText().find("startup.store_unavailable"), std::string::npos) << LogText();
  }
  {
    ServerOptions options = Options();
    const std::filesystem::path empty = dir() / "empty.db";
    std::ofstream(empty).flush();  // a store that lost its content
    options.store_url = "sqlite://" + empty.string();
    Sightlined server(options, log());
    EXPECT_EQ(server.Start(), Sightlined::StartError::kStoreUnavailable);
    EXPECT_NE(LogText().find("is an empty file (0 bytes)"), std::string::npos) << LogText();
  }
  {
    Sightlined first(Options(), log());
    ASSERT_EQ(first.Start(), Sightlined::StartError::kNone) << LogText();
    ServerOptions options = Options();
    options.listen = "127.0.0.1:" + std::to_string(first.port());
    options.store_url = "sqlite://" + (dir() / "other.db").string();
    Sightlined second(options, log());
    EXPECT_EQ(second.Start(), Sightlined::StartError::kListenFailed);
    EXPECT_NE(LogText().find("startup.listen_failed"), std::string::npos) << LogText();
  }
}

TEST_F(SightlinedTest, AnHttpListenerAndAuthOnServeTogether) {
  ServerOptions options = Options();
  options.http_listen = "127.0.0.1:0";
  options.auth = ServerOptions::Auth::kOn;
  Sightlined server(options, log());
  ASSERT_EQ(server.Start(), Sightlined::StartError::kNone) << LogText();
  EXPECT_GT(server.http_port(), 0);
  EXPECT_TRUE(server.auth());
  auto models = v1::ModelService::NewStub(grpc::CreateChannel(
      "127.0.0.1:" + std::to_string(server.port()), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  v1::ListModelsResponse listed;
  EXPECT_EQ(models->ListModels(&context, v1::ListModelsRequest(), &listed).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST(ServerOptions, FlagsOverrideDefaultsAndDurationsAreSeconds) {
  ServerOptions options;
  ASSERT_EQ(Parse({}, options), std::nullopt);
  EXPECT_EQ(options.listen, "127.0.0.1:50051");
  EXPECT_EQ(options.shutdown_grace, std::chrono::milliseconds(10'000));
  EXPECT_EQ(options.rate.burst, 2 * options.rate.per_second);
  EXPECT_EQ(options.auth, ServerOptions::Auth::kAuto);

  ServerOptions set;
  ASSERT_EQ(Parse({"--listen", "127.0.0.1:7", "--shutdown-grace", "2.5", "--job-lease", "12",
                   "--model-refresh", "0.25", "--rate-limit", "10", "--auth", "off", "--log-format",
                   "text", "--max-objects", "7", "--max-call-seconds", "9"},
                  set),
            std::nullopt);
  EXPECT_EQ(set.listen, "127.0.0.1:7");
  EXPECT_EQ(set.shutdown_grace, std::chrono::milliseconds(2500));
  EXPECT_EQ(set.job_lease, std::chrono::seconds(12));
  EXPECT_EQ(set.model_refresh, std::chrono::milliseconds(250));
  EXPECT_EQ(set.rate.burst, 20) << "the burst follows the rate unless given";
  EXPECT_EQ(set.auth, ServerOptions::Auth::kOff);
  EXPECT_EQ(set.log_format, Logger::Format::kText);
  EXPECT_EQ(set.limits.max_objects_per_request.value, 7);
  EXPECT_EQ(set.max_call, std::chrono::seconds(9));
}

TEST(ServerOptions, ABadFlagEndsWithANonZeroCode) {
  // Issue 18, item 11: NaN turned the rate limit off, and negative, zero or
  // infinite durations were taken.
  const std::vector<std::vector<std::string>> bad = {
      {"--threads", "0"},         {"--rate-limit", "nan"},  {"--rate-burst", "-1"},
      {"--shutdown-grace", "-1"}, {"--model-refresh", "0"}, {"--model-refresh", "-1"},
      {"--model-refresh", "inf"}, {"--token-cache", "nan"}, {"--shutdown-grace", "inf"}};
  for (const std::vector<std::string>& flag : bad) {
    ServerOptions options;
    testing::internal::CaptureStderr();
    const std::optional<int> code = Parse(flag, options);
    const std::string err = testing::internal::GetCapturedStderr();
    ASSERT_TRUE(code.has_value()) << flag[0] << " " << flag[1] << " was taken";
    EXPECT_NE(*code, 0);
    EXPECT_NE(err.find(flag[0]), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace sightline::server
