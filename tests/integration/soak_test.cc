// A bounded soak: SIGHTLINE_SOAK_SECONDS (default 120) of mixed traffic from
// two threads against one server, over gRPC and HTTP/JSON, including
// requests the server must refuse (too many objects, malformed JSON). Every
// call must answer as expected, and the heap the server holds when the
// traffic stops must be within 10 % (+ 2 MB) of what it held when the
// warm-up stopped: no leak per call.

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <httplib.h>  // after Eigen-using headers: resolv.h defines _res

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/integration_fixture.h"
#include "tests/support/sanitizers.h"

namespace sightline::integration {
namespace {

using Clock = std::chrono::steady_clock;

std::chrono::seconds SoakDuration() {
  const char* value = std::getenv("SIGHTLINE_SOAK_SECONDS");
  const int seconds = value != nullptr ? std::atoi(value) : 120;
  return std::chrono::seconds(std::max(10, seconds));
}

// Heap bytes in use differ between two quiet moments by what buffers and
// caches happen to hold (measured: up to 1.5 MB, either way, unrelated to
// the number of calls); more than this is kept per call.
constexpr long kSlackBytes = 2 << 20;

struct Memory {
  long heap_in_use = 0;
  long resident = 0;
};

class Soak : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    StopServer();
    // glibc's per-thread caches hold freed blocks its heap figures count as
    // in use (up to ~200 kB per thread, depending on the last calls);
    // without them the server's heap in use is what it really keeps.
    setenv("GLIBC_TUNABLES", "glibc.malloc.tcache_count=0", 1);
    StartServer({"--http-listen", "127.0.0.1:0"});
    unsetenv("GLIBC_TUNABLES");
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

  // The server's own account of its memory, from /metrics; 0 where missing.
  // A call's last work may end just after its client has the answer, so the
  // heap is the least of a few samples.
  Memory ServerMemory() {
    httplib::Client web("127.0.0.1", server().http_port());
    Memory memory;
    for (int sample = 0; sample < 3; ++sample) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const auto answer = web.Get("/metrics");
      if (!answer || answer->status != 200) return {};
      auto value = [&](const std::string& series) -> long {
        const size_t at = answer->body.find("\n" + series + ' ');
        if (at == std::string::npos) return 0;
        return long(std::strtod(answer->body.c_str() + at + series.size() + 2, nullptr));
      };
      const long heap = value("sightline_heap_bytes{state=\"in_use\"}");
      memory.heap_in_use = sample == 0 ? heap : std::min(memory.heap_in_use, heap);
      memory.resident = value("process_resident_memory_bytes");
    }
    return memory;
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
  // Under ASan the memory figures say nothing; the traffic still runs,
  // briefly, for the sanitizers to watch.
  const auto run_for =
      testing::kUnderAsan ? std::min(duration, std::chrono::seconds(20)) : duration;
  const bool check_memory = !testing::kUnderAsan;
  std::mutex mutex;
  std::vector<std::string> failures;
  std::atomic<long> calls{0};
  // Both threads send until `until`, then stop, so that what the server
  // holds afterwards is what it keeps between calls.
  auto traffic_until = [&](Clock::time_point until, long first) {
    auto worker = [&](int thread) {
      httplib::Client web("127.0.0.1", server().http_port());
      web.set_read_timeout(60);
      auto call = [&](long i) {
        if (const std::string failure = Call(thread, i, web); !failure.empty()) {
          std::lock_guard lock(mutex);
          if (failures.size() < 10) failures.push_back(failure);
        }
        ++calls;
      };
      for (long i = first + thread; Clock::now() < until; i += 2) call(i);
      // Buffers the server keeps are sized to the last calls: every phase
      // ends with the same round.
      for (long kind = 0; kind < 7; ++kind) call(kind);
    };
    std::thread a(worker, 0);
    std::thread b(worker, 1);
    a.join();
    b.join();
  };
  const auto start = Clock::now();
  traffic_until(start + run_for / 5, 0);
  const long warm_calls = calls.load();
  const Memory warm = ServerMemory();
  traffic_until(start + run_for, warm_calls);
  const Memory end = ServerMemory();

  std::ostringstream all;
  for (const std::string& failure : failures) all << "\n  " << failure;
  EXPECT_TRUE(failures.empty()) << failures.size()
                                << " unexpected answers (first 10):" << all.str();
  EXPECT_GT(calls.load() - warm_calls, 100);
  RecordProperty("calls", std::to_string(calls.load()));
  RecordProperty("heap_in_use_after_warmup", std::to_string(warm.heap_in_use));
  RecordProperty("heap_in_use_at_end", std::to_string(end.heap_in_use));
  RecordProperty("rss_after_warmup", std::to_string(warm.resident));
  RecordProperty("rss_at_end", std::to_string(end.resident));
  std::cout << "soak: " << calls.load() << " calls in " << run_for.count() << " s (" << warm_calls
            << " in the warm-up); server heap in use " << warm.heap_in_use / 1024
            << " kB after warm-up, " << end.heap_in_use / 1024 << " kB at the end; resident "
            << warm.resident / 1024 << " kB, " << end.resident / 1024 << " kB\n";
  if (check_memory) {
    ASSERT_GT(warm.heap_in_use, 0);
    ASSERT_GT(warm.resident, 0);
    // A leak of 100 bytes per call adds 2 MB over 20 000 calls (a 60 s soak
    // on a loaded machine); what buffers and caches hold stays bounded.
    EXPECT_LE(end.heap_in_use, warm.heap_in_use * 11 / 10 + kSlackBytes)
        << "the server's heap grew: memory is kept per call";
    // Resident memory also holds the arenas' high-water mark, which rises
    // when calls happen to overlap, more so on a loaded machine; it is
    // bounded only loosely, against a runaway (threads, buffers).
    EXPECT_LE(end.resident, warm.resident * 3 / 2) << "the server's resident memory ran away";
  }
}

}  // namespace
}  // namespace sightline::integration
