// The HTTP/JSON gateway's own work on a Recognize, in process (bench/RESULTS.md,
// "HTTP/JSON gateway"): what the gateway adds to a gRPC call besides the
// loopback hop (bench/run_gateway_bench.sh measures the whole trip).
//   JsonToRequests/<n>        the body of n objects (bench/crowd_request.h;
//                             8: one story_1 snapshot) to the serialized request
//   JsonStringToMessage/<n>   protobuf's own JSON parser on the same body, and
//                             serializing: the reference for the above
//   JsonToRequestsOverLimit   a body of 10 001 objects, refused (--max-objects)
//   ResponseToJson/<n>        a serialized RecognizeResponse of n instances of
//                             8 members to JSON, as the gateway answers (4:
//                             story_1's answer to a snapshot or the crowd, 5 kB)
//   MessageToJsonString/<n>   protobuf's own printer on the same answer
// Each runs 5 repetitions; the median is the figure to read.
#include <benchmark/benchmark.h>
#include <google/protobuf/util/json_util.h>

#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "bench/crowd_request.h"
#include "requests/http_transcoder.h"
#include "requests/validation.h"

namespace sightline::bench {
namespace {

namespace pb = google::protobuf;

constexpr int kRepetitions = 5;

const pb::MethodDescriptor& Recognize() {
  return *pb::DescriptorPool::generated_pool()->FindMethodByName(
      "sightline.v1.RecognitionService.Recognize");
}

std::string Json(const pb::Message& message) {
  std::string json;
  if (!pb::util::MessageToJsonString(message, &json).ok()) std::abort();
  return json;
}

// An answer as large as a crowd gives: n instances, each with 8 matched
// objects of the query.
std::string Answer(const v1::RecognizeRequest& request, int instances) {
  v1::RecognizeResponse response;
  for (int i = 0; i < instances; ++i) {
    v1::SceneInstance& instance = *response.add_instances();
    instance.set_category("Gedeck_Ende");
    instance.set_ism("Gedeck_Ende");
    instance.set_model_version(1);
    instance.set_confidence(0.875);
    instance.set_coverage(0.875);
    for (int m = 0; m < 8; ++m) {
      const int index = (i * 8 + m) % request.objects_size();
      const v1::ObjectObservation& object = request.objects(index);
      if (m == 0) *instance.mutable_reference_pose() = object.pose();
      v1::MatchedObject& matched = *instance.add_matched_objects();
      matched.mutable_model_object()->set_type(object.type());
      matched.mutable_model_object()->set_id(object.id());
      matched.set_input_index(index);
      *matched.mutable_input_object() = matched.model_object();
    }
  }
  return response.SerializeAsString();
}

void Register(const std::string& name, std::function<void(benchmark::State&)> run) {
  benchmark::RegisterBenchmark(name.c_str(), std::move(run))
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(kRepetitions)
      ->ReportAggregatesOnly(true);
}

int Run(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const auto data_dir = FindDataOrExplain("http_json_bench");
  if (!data_dir) return 0;
  const auto story = *data_dir / "demonstrations" / "story_1.json";

  const auto counted = requests::CountedFields(requests::Limits());
  for (int objects : {8, 5000}) {
    const auto body = std::make_shared<std::string>(Json(MakeCrowdRequest(story, objects)));
    Register("JsonToRequests/" + std::to_string(objects), [body, counted](benchmark::State& state) {
      std::vector<std::string> requests;
      for (auto _ : state) {
        if (!requests::JsonToRequests(Recognize(), *body, counted, requests).ok()) std::abort();
        benchmark::DoNotOptimize(requests);
      }
      state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * body->size()));
    });
    Register("JsonStringToMessage/" + std::to_string(objects), [body](benchmark::State& state) {
      for (auto _ : state) {
        v1::RecognizeRequest request;
        if (!pb::util::JsonStringToMessage(*body, &request).ok()) std::abort();
        std::string serialized = request.SerializeAsString();
        benchmark::DoNotOptimize(serialized);
      }
      state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * body->size()));
    });
  }
  const auto over = std::make_shared<std::string>(
      Json(MakeCrowdRequest(story, requests::Limits().max_objects_per_request.value + 1)));
  Register("JsonToRequestsOverLimit", [over, counted](benchmark::State& state) {
    std::vector<std::string> requests;
    for (auto _ : state) {
      benchmark::DoNotOptimize(requests::JsonToRequests(Recognize(), *over, counted, requests));
    }
  });
  for (int instances : {4, 100}) {
    const auto answer =
        std::make_shared<std::string>(Answer(MakeCrowdRequest(story, 5000), instances));
    Register("ResponseToJson/" + std::to_string(instances), [answer](benchmark::State& state) {
      std::string json;
      for (auto _ : state) {
        if (!requests::ResponseToJson(Recognize(), *answer, json).ok()) std::abort();
        benchmark::DoNotOptimize(json);
      }
    });
    Register("MessageToJsonString/" + std::to_string(instances), [answer](benchmark::State& state) {
      pb::util::JsonPrintOptions options;
      options.always_print_primitive_fields = true;
      for (auto _ : state) {
        v1::RecognizeResponse response;
        if (!response.ParseFromString(*answer)) std::abort();
        std::string json;
        if (!pb::util::MessageToJsonString(response, &json, options).ok()) std::abort();
        benchmark::DoNotOptimize(json);
      }
    });
  }

  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) { return sightline::bench::Run(argc, argv); }
