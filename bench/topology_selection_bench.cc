// Relation topology selection on the real data: per category, the star,
// complete and heuristic topologies and the three optimizers side by side,
// each judged on a fresh test set the search did not see. Optionally writes
// every optimizer's cost per iteration (for bench/plot_cost_history.py).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <thread>

#include "bench/bench_data.h"
#include "bench/synthetic_demonstration.h"
#include "core/ism_tree_builder.h"
#include "core/topology_selection/pair_recognizers.h"
#include "core/topology_selection/topology_selection.h"

namespace sightline::bench {
namespace {

struct Row {
  std::string topology;
  int relations = 0;
  core::TopologyEvaluation fresh;
  double learning_s = 0.0;
  int evaluations = 0;
  std::string termination;
  std::string search_fp = "";
  double own_us = 0.0;  // median per own snapshot
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string Percent(int count, int total) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f (%d/%d)", total > 0 ? 100.0 * count / total : 0.0, count,
                total);
  return text;
}

void PrintRow(const Row& row) {
  std::printf("| %s | %d | %s | %s | %s | %.1f | %.1f | %.3f | %d | %s |\n", row.topology.c_str(),
              row.relations, row.search_fp.c_str(),
              Percent(row.fresh.false_positives, row.fresh.invalid_count).c_str(),
              Percent(row.fresh.false_negatives, row.fresh.valid_count).c_str(),
              row.fresh.mean_recognition_us, row.own_us, row.learning_s, row.evaluations,
              row.termination.c_str());
  std::fflush(stdout);
}

// With `topology`, learned with the default parameters.
double OwnSnapshotsMedianUs(const Category& category, const core::Tracks& tracks,
                            const std::vector<core::ObjectSymmetry>& symmetry,
                            const core::RelationTopology& topology) {
  return bench::OwnSnapshotsMedianUs(category, core::SceneRecognizer(core::BuildIsmTree(
                                                   category.name, tracks, symmetry, topology, {})));
}

struct Settings {
  uint64_t seed = 1;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  core::SelectionOptions selection;
  std::string history_csv;
  // "default": what `sightline learn` does (core::Learn with its defaults).
  std::vector<std::string> optimizers = {"default", "hill", "annealing", "record"};
};

void RunCategory(const Category& category, const Settings& settings, std::ofstream* history) {
  const core::Tracks tracks = core::MakeTracks(category.snapshots);
  const int n = static_cast<int>(tracks.objects.size());
  const std::vector<core::ObjectSymmetry> symmetry =
      core::TrackSymmetries(tracks, category.symmetries);
  const core::RecognitionParameters parameters;
  core::SelectionOptions options = settings.selection;
  options.seed = settings.seed;
  options.evaluator.threads = settings.threads;

  const auto setup = std::chrono::steady_clock::now();
  // Labelled pair by pair, as learning does: equal to the complete
  // topology's recognition (RelationsRejectAloneWhatTheirTreesReject...).
  const core::PairRecognizers pairs(tracks, symmetry, parameters, settings.threads);
  core::TestSetOptions fresh_options = options.test_set;
  fresh_options.seed = settings.seed + 1;
  fresh_options.confidence_threshold = options.evaluator.confidence_threshold;
  core::TestSet fresh = core::GenerateTestSet(
      tracks,
      [&](const std::vector<core::ObjectObservation>& objects) {
        return pairs.AcceptsAll(objects, fresh_options.confidence_threshold);
      },
      fresh_options, settings.threads);
  const double fresh_s = Seconds(setup);
  core::TopologyEvaluator judge(category.name, tracks, symmetry, parameters, fresh,
                                options.evaluator);

  std::printf("\n### %s (%d objects, %d snapshots, %zu possible relations)\n\n",
              category.name.c_str(), n, tracks.snapshot_count,
              core::RelationTopology::Complete(n).relations().size());
  std::printf(
      "Fresh test set (seed %llu): %zu invalid, %zu valid (%d of them demonstrated snapshots) of "
      "%d draws, %.2f s.\n\n",
      static_cast<unsigned long long>(fresh_options.seed), fresh.invalid.size(), fresh.valid.size(),
      fresh.demonstrated, fresh.draws, fresh_s);
  std::printf(
      "| topology | relations | FP %% seen | FP %% | FN %% | recognition µs (CPU) | own snapshots "
      "µs "
      "(median) | learning s | evaluations | termination |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");

  auto fixed = [&](const std::string& label, core::TopologyStrategy strategy) {
    core::LearnOptions learn;
    learn.strategy = strategy;
    learn.symmetries = category.symmetries;
    const auto start = std::chrono::steady_clock::now();
    const core::LearnResult learned = core::Learn(category.name, category.snapshots, learn);
    const double learning_s = Seconds(start);
    if (!learned.ok()) throw std::runtime_error(learned.error().message);
    PrintRow({label, learned.summary.relation_count,
              judge.EvaluateOn(learned.model().topology, fresh), learning_s, 0, "", "",
              OwnSnapshotsMedianUs(category, tracks, symmetry, learned.model().topology)});
  };
  fixed("star", core::TopologyStrategy::kStar);
  fixed("complete", core::TopologyStrategy::kComplete);
  fixed("heuristic", core::TopologyStrategy::kHeuristic);

  for (const std::string& name : settings.optimizers) {
    if (name == "default") {
      core::LearnOptions learn;
      learn.symmetries = category.symmetries;
      // What the server gives a learning job: --selection-threads, one per core.
      learn.selection.evaluator.threads = settings.threads;
      learn.selection.evaluator.scattered_sample = settings.selection.evaluator.scattered_sample;
      const auto start = std::chrono::steady_clock::now();
      const core::LearnResult learned = core::Learn(category.name, category.snapshots, learn);
      const double learning_s = Seconds(start);
      if (!learned.ok()) throw std::runtime_error(learned.error().message);
      const core::LearnSummary& summary = learned.summary;
      PrintRow({"default", summary.relation_count,
                judge.EvaluateOn(learned.model().topology, fresh), learning_s, summary.evaluations,
                summary.termination, "",
                OwnSnapshotsMedianUs(category, tracks, symmetry, learned.model().topology)});
      continue;
    }
    core::SelectionOptions run = options;
    run.optimizer.kind = name == "hill"        ? core::OptimizerKind::kHillClimbing
                         : name == "annealing" ? core::OptimizerKind::kSimulatedAnnealing
                                               : core::OptimizerKind::kRecordHunt;
    const auto start = std::chrono::steady_clock::now();
    const core::SelectionResult selected =
        core::SelectTopology(category.name, tracks, symmetry, parameters, run);
    const double learning_s = Seconds(start);
    PrintRow({core::ToString(run.optimizer.kind),
              static_cast<int>(selected.topology.relations().size()), selected.on_fresh_set,
              learning_s, selected.search.evaluations, selected.termination,
              Percent(selected.on_search_set.false_positives, selected.on_search_set.invalid_count),
              OwnSnapshotsMedianUs(category, tracks, symmetry, selected.topology)});
    if (history) {
      for (const core::OptimizerStep& step : selected.search.history) {
        *history << category.name << ',' << core::ToString(run.optimizer.kind) << ','
                 << step.iteration << ',' << step.evaluations << ',' << step.elapsed_s << ','
                 << step.current_cost << ',' << step.best_cost << '\n';
      }
    }
  }
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  using namespace sightline;
  bench::Settings settings;
  std::vector<std::string> only;
  std::vector<int> synthetic_objects = {15, 20};
  int synthetic_snapshots = 100;
  CLI::App app{"Relation topology selection on the real data and a synthetic scene"};
  app.add_option("--seed", settings.seed, "seed of the search's test set (the fresh one: +1)");
  app.add_option("--threads", settings.threads, "evaluation threads");
  app.add_option("--category", only, "only these categories (repeatable)");
  app.add_option("--optimizer", settings.optimizers, "hill, annealing, record (repeatable)");
  app.add_option("--invalid", settings.selection.test_set.invalid_target,
                 "invalid test configurations to draw");
  app.add_option("--valid", settings.selection.test_set.valid_target,
                 "valid test configurations to keep");
  app.add_option("--max-draws", settings.selection.test_set.max_draws,
                 "test configurations drawn at most (with --invalid as large: exactly this many)");
  app.add_option("--neighbours", settings.selection.optimizer.max_neighbours,
                 "neighbours sampled per step (-1: all)");
  app.add_option("--time-budget", settings.selection.optimizer.time_budget_s, "seconds per search");
  app.add_option("--max-evaluations", settings.selection.optimizer.max_evaluations,
                 "topologies per search");
  app.add_option("--fp-weight", settings.selection.weights.false_positives,
                 "cost weight of false positives");
  app.add_option("--fn-weight", settings.selection.weights.false_negatives,
                 "weight of the false-negative rate in the cost");
  app.add_option("--runtime-weight", settings.selection.weights.runtime,
                 "cost weight of recognition effort");
  app.add_option("--max-height", settings.selection.evaluator.max_tree_height, "tree height bound");
  app.add_option("--scattered", settings.selection.evaluator.scattered_sample,
                 "scattered arrangements added to the effort sample (default learning too)");
  app.add_option("--synthetic-objects", synthetic_objects,
                 "objects of each synthetic scene (repeatable; 0: none)");
  app.add_option("--synthetic-snapshots", synthetic_snapshots,
                 "demonstration snapshots of each synthetic scene");
  app.add_option("--history-csv", settings.history_csv, "write cost per iteration here");
  CLI11_PARSE(app, argc, argv);

  std::vector<bench::Category> categories;
  if (auto dir = bench::FindDataOrExplain("topology_selection_bench")) {
    categories = bench::LoadAllCategories(*dir);
  }
  for (int objects : synthetic_objects) {
    if (objects > 0)
      categories.push_back(bench::SyntheticCategory(objects, synthetic_snapshots, settings.seed));
  }

  std::ofstream history;
  if (!settings.history_csv.empty()) {
    history.open(settings.history_csv);
    history << "category,optimizer,iteration,evaluations,elapsed_s,current_cost,best_cost\n";
  }
  for (const auto& category : categories) {
    if (!only.empty() && std::find(only.begin(), only.end(), category.name) == only.end()) continue;
    bench::RunCategory(category, settings, history.is_open() ? &history : nullptr);
  }
  return 0;
}
