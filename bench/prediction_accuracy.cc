// Pose prediction accuracy on the real demonstrations, side by side with the
// original's figures (issue 4; bench/RESULTS.md): every 5th snapshot, each
// object removed in turn, the rest recognized and the removed one predicted.
//   prediction_accuracy [--optimized-budget N]
// prints one Markdown row per (categories, topology).
#include "tests/support/prediction_accuracy.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "bench/bench_data.h"

namespace sightline::bench {
namespace {

struct Row {
  std::string scope;
  core::TopologyStrategy strategy;
};

void Measure(const std::filesystem::path& data, const Row& row, int max_evaluations) {
  const std::vector<std::string> names =
      row.scope == "gedeck" ? std::vector<std::string>{"gedeck"} : Story1Categories();
  int cases = 0, hits = 0, within_10cm = 0;
  std::vector<double> medians, ms;
  double learn_s = 0.0;
  for (const Category& category : LoadCategories(data, "story_1.json", names)) {
    core::LearnOptions options = LearnOptionsFor(category, row.strategy);
    options.selection.optimizer.time_budget_s = 0;  // an evaluation budget: reproducible
    options.selection.optimizer.max_evaluations = max_evaluations;
    const auto start = std::chrono::steady_clock::now();
    core::LearnResult learned = core::Learn(category.name, category.snapshots, options);
    learn_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!learned.ok()) throw std::runtime_error(category.name + ": " + learned.error().message);
    const core::SceneRecognizer recognizer(std::move(learned.model()));
    const testing::PredictionAccuracy accuracy =
        testing::MeasurePredictionAccuracy(recognizer, category.snapshots, 5, {});
    const testing::PredictionAccuracy loose =
        testing::MeasurePredictionAccuracy(recognizer, category.snapshots, 5, {}, 0.10, 180.0);
    for (size_t i = 0; i < accuracy.cases.size(); ++i) {
      ++cases;
      hits += accuracy.cases[i].hit ? 1 : 0;
      within_10cm += loose.cases[i].hit ? 1 : 0;
      medians.push_back(accuracy.cases[i].median_m);
      ms.push_back(accuracy.cases[i].milliseconds);
    }
  }
  std::sort(ms.begin(), ms.end());
  std::printf("| %s | %s | %d | %.1f %% | %.1f %% | %.2f cm | %.3f / %.3f ms | %.1f s |\n",
              row.scope.c_str(), core::ToString(row.strategy), cases, 100.0 * hits / cases,
              100.0 * within_10cm / cases, 100.0 * testing::PredictionAccuracy::Median(medians),
              testing::PredictionAccuracy::Median(ms), ms[ms.size() * 99 / 100], learn_s);
  std::fflush(stdout);
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  CLI::App app{"Pose prediction accuracy on story_1, as the original measured it"};
  int max_evaluations = 2000;
  app.add_option("--optimized-budget", max_evaluations,
                 "topology evaluations of the default (optimized) learning");
  CLI11_PARSE(app, argc, argv);
  const auto data = sightline::bench::FindDataOrExplain("prediction_accuracy");
  if (!data) return 0;
  using sightline::core::TopologyStrategy;
  std::printf(
      "| scope | model | cases | within 5 cm and 15° | within 10 cm | median of medians | "
      "prediction median / p99 | learning |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& row :
       std::vector<sightline::bench::Row>{{"gedeck", TopologyStrategy::kStar},
                                          {"gedeck", TopologyStrategy::kHeuristic},
                                          {"gedeck", TopologyStrategy::kOptimized},
                                          {"story_1", TopologyStrategy::kHeuristic},
                                          {"story_1", TopologyStrategy::kOptimized}})
    sightline::bench::Measure(*data, row, max_evaluations);
  return 0;
}
