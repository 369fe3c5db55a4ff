// Recognition and learning on the real demonstrations (issue 2, "Benchmarks"):
//   Recognize/<category>/<topology>/clutter:<k>  one model, the category's middle
//       snapshot plus k objects of types the model does not contain
//   RecognizeStory1/<topology>/query:<category>  all four story_1 models on one
//       story_1 snapshot, the issue's < 1 ms target (single thread, in process)
//   RecognizeCrowd/<category>/optimized/{tables,heap}:<n>  n objects without
//       ids, story_1 categories: copies of the middle snapshot on a grid, or
//       the snapshot among its own types strewn densely; 2 cm / 4 degrees of noise
//   Learn/<category>/<topology>                  learning one model
// Topologies: star, complete, and optimized (the default learning, which
// takes a while to set up: each model is learned once before measuring).
// Each runs 5 repetitions; the median is the figure to read.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "core/learner.h"
#include "core/scene_recognizer.h"
#include "formats/demonstration_file.h"
#include "tests/support/perturbation.h"

namespace sightline::bench {
namespace {

// Optimized is what the default `sightline learn` gives.
constexpr std::array kStrategies = {core::TopologyStrategy::kStar,
                                    core::TopologyStrategy::kComplete,
                                    core::TopologyStrategy::kOptimized};
constexpr std::array kClutterCounts = {0, 10, 50};
constexpr int kRepetitions = 5;
// Crowds of id-less copies of a snapshot: total objects, and metres between
// the copies (story_1's scenes are about a metre across).
constexpr std::array kCrowdObjects = {100, 1000, 10000};
constexpr double kCrowdSpacing = 3.0;

struct LearnedCategory {
  Category data;
  // Indexed like kStrategies.
  std::array<std::unique_ptr<core::SceneRecognizer>, kStrategies.size()> recognizers;
};

const std::vector<core::ObjectObservation>& MiddleSnapshot(const Category& category) {
  return category.snapshots[category.snapshots.size() / 2].objects;
}

// Object database types that are none of the category's.
std::vector<std::string> UnrelatedTypes(const std::vector<std::string>& database_types,
                                        const Category& category) {
  std::set<std::string> own;
  for (const auto& snapshot : category.snapshots) {
    for (const auto& o : snapshot.objects) own.insert(o.type);
  }
  std::vector<std::string> out;
  for (const std::string& type : database_types) {
    if (own.count(type) == 0) out.push_back(type);
  }
  return out;
}

double BestConfidence(const std::vector<core::SceneInstance>& instances) {
  return instances.empty() ? 0.0 : instances.front().confidence;
}

void Recognize(benchmark::State& state, const core::SceneRecognizer* recognizer,
               const std::vector<core::ObjectObservation>& query) {
  for (auto _ : state) {
    auto instances = recognizer->Recognize(query);
    benchmark::DoNotOptimize(instances.data());
  }
  state.counters["objects"] = static_cast<double>(query.size());
  state.counters["confidence"] = BestConfidence(recognizer->Recognize(query));
}

void RecognizeAll(benchmark::State& state,
                  const std::vector<const core::SceneRecognizer*>& recognizers,
                  const std::vector<core::ObjectObservation>& query) {
  for (auto _ : state) {
    for (const core::SceneRecognizer* recognizer : recognizers) {
      auto instances = recognizer->Recognize(query);
      benchmark::DoNotOptimize(instances.data());
    }
  }
  state.counters["objects"] = static_cast<double>(query.size());
}

void Learn(benchmark::State& state, const Category* category, core::TopologyStrategy strategy) {
  const core::LearnOptions options = LearnOptionsFor(*category, strategy);
  core::LearnSummary summary;
  for (auto _ : state) {
    core::LearnResult result = core::Learn(category->name, category->snapshots, options);
    benchmark::DoNotOptimize(result.outcome);
    summary = result.summary;
  }
  state.counters["isms"] = summary.ism_count;
  state.counters["relation_poses"] = static_cast<double>(summary.stored_relation_poses);
}

template <typename Function>
void Register(const std::string& name, benchmark::TimeUnit unit, Function function) {
  benchmark::RegisterBenchmark(name.c_str(), function)
      ->Repetitions(kRepetitions)
      ->ReportAggregatesOnly(true)
      ->Unit(unit);
}

int Run(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const auto data_dir = FindDataOrExplain("recognition_bench");
  if (!data_dir) return 0;

  std::vector<std::string> database_types;
  for (const auto& type : formats::ParseObjectDatabaseJson(
           testing::ReadFile(*data_dir / "env" / "object_database.json"))) {
    database_types.push_back(type.type());
  }

  // Learned up front, outside any measurement; the Learn/ benchmarks time it.
  std::vector<std::unique_ptr<LearnedCategory>> categories;
  for (const auto& [file, names] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"story_1.json", Story1Categories()},
           {"scene_complex_ab.json", {"Scene_Complex_A", "Scene_Complex_B"}}}) {
    for (Category& category : LoadCategories(*data_dir, file, names)) {
      auto learned = std::make_unique<LearnedCategory>();
      learned->data = std::move(category);
      for (size_t s = 0; s < kStrategies.size(); ++s) {
        learned->recognizers[s] = std::make_unique<core::SceneRecognizer>(
            std::move(LearnOrThrow(learned->data, kStrategies[s]).model()));
      }
      categories.push_back(std::move(learned));
    }
  }

  // Queries live as long as the benchmarks that capture them by reference.
  std::vector<std::unique_ptr<std::vector<core::ObjectObservation>>> queries;
  auto keep = [&](std::vector<core::ObjectObservation> query)
      -> const std::vector<core::ObjectObservation>& {
    return *queries.emplace_back(
        std::make_unique<std::vector<core::ObjectObservation>>(std::move(query)));
  };

  for (const auto& learned : categories) {
    const std::vector<std::string> unrelated = UnrelatedTypes(database_types, learned->data);
    for (int clutter : kClutterCounts) {
      std::mt19937 rng(1000u + static_cast<unsigned>(clutter));
      const auto& query =
          keep(testing::WithClutter(MiddleSnapshot(learned->data), unrelated, clutter, rng));
      for (size_t s = 0; s < kStrategies.size(); ++s) {
        Register("Recognize/" + learned->data.name + "/" + core::ToString(kStrategies[s]) +
                     "/clutter:" + std::to_string(clutter),
                 benchmark::kMicrosecond,
                 [recognizer = learned->recognizers[s].get(), &query](benchmark::State& state) {
                   Recognize(state, recognizer, query);
                 });
      }
    }
  }

  // The first four categories are story_1's.
  for (size_t s = 0; s < kStrategies.size(); ++s) {
    std::vector<const core::SceneRecognizer*> story1;
    for (size_t c = 0; c < Story1Categories().size(); ++c)
      story1.push_back(categories[c]->recognizers[s].get());
    for (size_t c = 0; c < Story1Categories().size(); ++c) {
      const auto& query = MiddleSnapshot(categories[c]->data);
      Register(std::string("RecognizeStory1/") + core::ToString(kStrategies[s]) +
                   "/query:" + categories[c]->data.name,
               benchmark::kMicrosecond,
               [story1, &query](benchmark::State& state) { RecognizeAll(state, story1, query); });
    }
  }

  // Class-only detectors: near-linear in the objects is the target, so the
  // time per object should stay flat. "tables": a room of many laid tables;
  // "heap": the category's types strewn over one 3 m x 3 m x 1 m box, ever
  // denser.
  for (size_t c = 0; c < Story1Categories().size(); ++c) {
    const auto& snapshot = MiddleSnapshot(categories[c]->data);
    std::vector<std::string> own;
    for (const core::ObjectObservation& o : snapshot) own.push_back(o.type);
    for (int objects : kCrowdObjects) {
      std::mt19937 rng(2000u + static_cast<unsigned>(objects));
      const int copies = std::max(1, objects / static_cast<int>(snapshot.size()));
      auto heap =
          testing::WithClutter(snapshot, own, objects - static_cast<int>(snapshot.size()), rng);
      for (core::ObjectObservation& o : heap) o.id.clear();
      for (const auto& [kind, query] :
           {std::pair{"tables",
                      &keep(testing::WithDetectorNoise(
                          testing::Crowd(snapshot, copies, kCrowdSpacing, rng), 0.02, 4.0, rng))},
            std::pair{"heap",
                      &keep(testing::WithDetectorNoise(std::move(heap), 0.02, 4.0, rng))}}) {
        Register("RecognizeCrowd/" + categories[c]->data.name + "/optimized/" + kind + ":" +
                     std::to_string(query->size()),
                 benchmark::kMillisecond,
                 [recognizer = categories[c]->recognizers.back().get(), objects = query](
                     benchmark::State& state) { Recognize(state, recognizer, *objects); });
      }
    }
  }

  for (const auto& learned : categories) {
    for (core::TopologyStrategy strategy : kStrategies) {
      Register("Learn/" + learned->data.name + "/" + core::ToString(strategy),
               benchmark::kMillisecond,
               [category = &learned->data, strategy](benchmark::State& state) {
                 Learn(state, category, strategy);
               });
    }
  }

  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) { return sightline::bench::Run(argc, argv); }
