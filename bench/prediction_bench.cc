// Pose prediction time (issue 4, "Benchmarks"), recognition excluded:
//   Predict/<category>/<topology>/missing:<k>   a story_1 snapshot (the
//       category's middle one) with its last k objects removed
//   PredictSynthetic/snapshots:<n>/missing:<k>  a synthetic 8-object category
//       demonstrated n times: the time against the demonstration length
// Default options (1000 poses, 20 draws). Each runs 5 repetitions.
#include <benchmark/benchmark.h>

#include <memory>

#include "bench/bench_data.h"
#include "bench/synthetic_demonstration.h"
#include "core/pose_prediction/pose_predictor.h"

namespace sightline::bench {
namespace {

constexpr int kRepetitions = 5;

struct Query {
  std::shared_ptr<const core::SceneRecognizer> recognizer;
  std::vector<core::ObjectObservation> found;
  std::vector<core::PredictionSource> sources;
};

Query MakeQuery(std::shared_ptr<const core::SceneRecognizer> recognizer,
                const core::Snapshot& snapshot, int missing) {
  Query query{std::move(recognizer), snapshot.objects, {}};
  query.found.resize(query.found.size() - static_cast<size_t>(missing));
  core::RecognitionOptions options;
  options.max_instances = 3;
  for (core::SceneInstance& instance : query.recognizer->Recognize(query.found, options))
    query.sources.push_back({&query.recognizer->model(), std::move(instance)});
  return query;
}

void Run(benchmark::State& state, const Query& query) {
  size_t poses = 0;
  for (auto _ : state) {
    auto predicted = core::PredictPoses(query.sources, query.found, {});
    poses = predicted.size();
    benchmark::DoNotOptimize(predicted.data());
  }
  state.counters["poses"] = static_cast<double>(poses);
  state.counters["instances"] = static_cast<double>(query.sources.size());
}

void Register(const std::filesystem::path& data) {
  for (const auto strategy : {core::TopologyStrategy::kStar, core::TopologyStrategy::kHeuristic}) {
    for (Category& category : LoadCategories(data, "story_1.json", Story1Categories())) {
      auto recognizer = std::make_shared<const core::SceneRecognizer>(
          std::move(LearnOrThrow(category, strategy).model()));
      const core::Snapshot& middle = category.snapshots[category.snapshots.size() / 2];
      const int objects = static_cast<int>(middle.objects.size());
      for (int missing : {1, 2, 4, objects - 2}) {
        auto query = std::make_shared<Query>(MakeQuery(recognizer, middle, missing));
        benchmark::RegisterBenchmark(("Predict/" + category.name + "/" + core::ToString(strategy) +
                                      "/missing:" + std::to_string(missing))
                                         .c_str(),
                                     [query](benchmark::State& state) { Run(state, *query); })
            ->Unit(benchmark::kMicrosecond)
            ->Repetitions(kRepetitions)
            ->ReportAggregatesOnly(true);
      }
    }
  }
}

void RegisterSynthetic() {
  for (int snapshots : {10, 100, 1000}) {
    const Category category = SyntheticCategory(8, snapshots, 7);
    auto recognizer = std::make_shared<const core::SceneRecognizer>(
        std::move(LearnOrThrow(category, core::TopologyStrategy::kStar).model()));
    for (int missing : {1, 4}) {
      auto query = std::make_shared<Query>(MakeQuery(recognizer, category.snapshots[0], missing));
      benchmark::RegisterBenchmark(("PredictSynthetic/snapshots:" + std::to_string(snapshots) +
                                    "/missing:" + std::to_string(missing))
                                       .c_str(),
                                   [query](benchmark::State& state) { Run(state, *query); })
          ->Unit(benchmark::kMicrosecond)
          ->Repetitions(kRepetitions)
          ->ReportAggregatesOnly(true);
    }
  }
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  sightline::bench::RegisterSynthetic();
  if (const auto data = sightline::bench::FindDataOrExplain("prediction_bench"))
    sightline::bench::Register(*data);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
