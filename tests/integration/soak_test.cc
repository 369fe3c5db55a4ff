// A bounded soak: SIGHTLINE_SOAK_SECONDS (default 120) of mixed traffic from
// two threads against one server, over gRPC and HTTP/JSON, including
// requests the server must refuse (too many objects, malformed JSON). Every
// call must answer as expected, and the server's resident memory at the end
// must be within 10 % of what it was after the warm-up: no leak per call.

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <httplib.h>  // after Eigen-using headers: resolv.h defines _res

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/integration_fixture.h"

// gcc says __SANITIZE_ADDRESS__; clang 14 only __has_feature.
#if defined(__has_feature)
#define SIGHTLINE_HAS_ASAN __has_feature(address_sanitizer)
#else
#define SIGHTLINE_HAS_ASAN 0
#endif

namespace sightline::integration {
namespace {

using Clock = std::chrono::steady_clock;

// VmRSS of `pid` in kB; 0 if unreadable.
long ResidentKb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      long kb = 0;
      status >> kb;
      return kb;
    }
    status.ignore(1 << 16, '\n');
  }
  return 0;
}

std::chrono::seconds SoakDuration() {
  const char* value = std::getenv("SIGHTLINE_SOAK_SECONDS");
  const int seconds = value != nullptr ? std::atoi(value) : 120;
  return std::chrono::seconds(std::max(10, seconds));
}

class Soak : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    StopServer();
    StartServer({"--http-listen", "127.0.0.1:0"});
    UploadExamples();
    for (const std::string category : {"breakfast_setting", "coffee_corner"}) {
      const v1::Job job = LearnAndWait(category, v1::TOPOLOGY_STRATEGY_STAR);
      ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
    }
    for (auto& object : ExampleQuery("breakfast_complete")) *good_.add_objects() = object;
    std::string json;
    ASSERT_TRUE(google::protobuf::util::MessageToJsonString(good_, &json).ok());
    good_json_ = json;
    oversized_ = good_;
    while (oversized_.objects_size() <= 10'000) {
      v1::ObjectObservation clutter = good_.objects(0);
      clutter.set_type("Clutter");
      clutter.set_id(std::to_string(oversized_.objects_size()));
      *oversized_.add_objects() = clutter;
    }
    for (auto& object : ExampleQuery("breakfast_partial")) *predict_.add_objects() = object;
    predict_.add_categories("breakfast_setting");
  }

  // One call of kind `i % 7` from thread `thread`; "" if it answered as
  // expected, else what went wrong.
  std::string Call(int thread, long i, httplib::Client& web) {
    grpc::ClientContext context;
    SetDeadline(context);
    switch (i % 7) {
      case 0: {
        v1::RecognizeResponse response;
        const grpc::Status s = recognition().Recognize(&context, good_, &response);
        if (!s.ok()) return "Recognize: " + StatusText(s);
        if (response.instances_size() == 0 || response.instances(0).confidence() < 0.99)
          return "Recognize: " + response.ShortDebugString().substr(0, 200);
        return "";
      }
      case 1: {
        v1::RecognizeResponse response;
        const grpc::Status s = recognition().Recognize(&context, oversized_, &response);
        if (s.error_code() != grpc::StatusCode::RESOURCE_EXHAUSTED)
          return "oversized Recognize: " + StatusText(s);
        return "";
      }
      case 2: {
        v1::PredictPosesResponse response;
        const grpc::Status s = recognition().PredictPoses(&context, predict_, &response);
        if (!s.ok()) return "PredictPoses: " + StatusText(s);
        if (response.poses_size() == 0) return "PredictPoses: no poses";
        return "";
      }
      case 3: {
        v1::GetModelRequest request;
        request.set_name("coffee_corner");
        request.set_view(v1::MODEL_VIEW_FULL);
        v1::SceneModel model;
        const grpc::Status s = models().GetModel(&context, request, &model);
        return s.ok() ? "" : "GetModel: " + StatusText(s);
      }
      case 4: {
        v1::Demonstration stored;
        const grpc::Status s =
            Upload(UploadMessages(SyntheticScene("soak_" + std::to_string(thread), 3, 3)), &stored);
        if (!s.ok()) return "UploadDemonstration: " + StatusText(s);
        v1::DeleteDemonstrationRequest request;
        request.set_id(stored.id());
        v1::DeleteDemonstrationResponse response;
        const grpc::Status d = demos().DeleteDemonstration(&context, request, &response);
        return d.ok() ? "" : "DeleteDemonstration: " + StatusText(d);
      }
      case 5: {
        const auto answer =
            web.Post("/v1/RecognitionService/Recognize", good_json_, "application/json");
        if (!answer || answer->status != 200)
          return "HTTP Recognize: " + (answer ? answer->body.substr(0, 200) : "no answer");
        return "";
      }
      default: {
        const auto answer =
            web.Post("/v1/RecognitionService/Recognize", "{\"objects\": [", "application/json");
        if (!answer || answer->status != 400)
          return "HTTP malformed JSON: " + (answer ? answer->body.substr(0, 200) : "no answer");
        return "";
      }
    }
  }

  v1::RecognizeRequest good_;
  v1::RecognizeRequest oversized_;
  v1::PredictPosesRequest predict_;
  std::string good_json_;
};

TEST_F(Soak, MixedTrafficFromTwoThreadsAnswersEveryCallAndKeepsMemoryFlat) {
  const auto duration = SoakDuration();
#if defined(__SANITIZE_ADDRESS__) || SIGHTLINE_HAS_ASAN
  // ASan holds freed memory in quarantine, so RSS says nothing here; the
  // traffic still runs, briefly, for the sanitizers to watch.
  const auto run_for = std::min(duration, std::chrono::seconds(20));
  const bool check_memory = false;
#else
  const auto run_for = duration;
  const bool check_memory = true;
#endif
  const auto start = Clock::now();
  const auto warm = start + run_for / 5;
  const auto end = start + run_for;

  std::mutex mutex;
  std::vector<std::string> failures;
  std::atomic<long> calls{0};
  std::atomic<int> warmed{0};
  long warm_kb = 0;
  auto worker = [&](int thread) {
    httplib::Client web("127.0.0.1", server().http_port());
    web.set_read_timeout(60);
    bool counted_warm = false;
    for (long i = thread; Clock::now() < end; ++i) {
      if (const std::string failure = Call(thread, i, web); !failure.empty()) {
        std::lock_guard lock(mutex);
        if (failures.size() < 10) failures.push_back(failure);
      }
      ++calls;
      if (!counted_warm && Clock::now() >= warm) {
        counted_warm = true;
        if (++warmed == 2) warm_kb = ResidentKb(server().pid());  // both past warm-up
      }
    }
  };
  std::thread first(worker, 0);
  std::thread second(worker, 1);
  first.join();
  second.join();
  const long end_kb = ResidentKb(server().pid());

  std::ostringstream all;
  for (const std::string& failure : failures) all << "\n  " << failure;
  EXPECT_TRUE(failures.empty()) << failures.size()
                                << " unexpected answers (first 10):" << all.str();
  EXPECT_GT(calls.load(), 100);
  RecordProperty("calls", std::to_string(calls.load()));
  RecordProperty("rss_after_warmup_kb", std::to_string(warm_kb));
  RecordProperty("rss_at_end_kb", std::to_string(end_kb));
  std::cout << "soak: " << calls.load() << " calls in " << run_for.count() << " s; server RSS "
            << warm_kb << " kB after warm-up, " << end_kb << " kB at the end\n";
  if (check_memory) {
    ASSERT_GT(warm_kb, 0);
    EXPECT_LE(end_kb, warm_kb * 11 / 10) << "the server's memory grew by more than 10 %";
  }
}

}  // namespace
}  // namespace sightline::integration
