// Recognition under a real detector's noise, and what it still refuses, on
// every shared category (bench/RESULTS.md, "Recognition that survives a
// real detector"). Not a timed test: it prints tables.
//
// For each category and topology (star, complete, and the default
// learning's, which is what users get), up to --snapshots of the category's
// own snapshots that hold all of its objects, evenly spaced, each --draws
// times:
//   noisy rows      the snapshot under detector noise (position sigma per
//                   coordinate x rotation-angle sigma), the mean confidence of
//                   the category's best instance;
//   rigid           the snapshot turned about the vertical and moved;
//   displaced       one object moved 30-60 cm horizontally, or turned by
//                   90-180 degrees about an axis its shape shows the turn
//                   about: how often the best instance matches that object;
//   invalid         the learning test-set generator's invalid configurations
//                   (labelled by the complete topology): how often one is
//                   accepted at 0.99, and their mean confidence.
// With --declared, every noisy and displaced query also declares the noise
// it was made with (RecognitionParameters::detector_noise).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "core/learner.h"
#include "core/scene_recognizer.h"
#include "core/topology_selection/test_set.h"
#include "core/tracks.h"
#include "tests/support/perturbation.h"

namespace sightline::bench {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
const std::vector<double> kPositionSigmas = {0.01, 0.02, 0.03, 0.05};
const std::vector<double> kAngleSigmas = {2.0, 5.0, 10.0};

struct Mean {
  double sum = 0.0;
  int n = 0;
  void Add(double x) {
    sum += x;
    ++n;
  }
  double value() const { return n == 0 ? 0.0 : sum / n; }
};

// Rows by name, columns by topology.
using Table = std::map<std::string, std::map<std::string, Mean>>;

double BestConfidence(const core::SceneRecognizer& recognizer,
                      const std::vector<core::ObjectObservation>& objects,
                      const core::RecognitionOptions& options,
                      core::SceneInstance* best = nullptr) {
  const auto instances = recognizer.Recognize(objects, options);
  if (instances.empty()) return 0.0;
  if (best != nullptr) *best = instances.front();
  return instances.front().confidence;
}

bool Matches(const core::SceneInstance& instance, int input) {
  return std::any_of(instance.matched.begin(), instance.matched.end(),
                     [&](const core::MatchedObject& m) { return m.input_index == input; });
}

std::string NoiseRow(double position_m, double angle_deg) {
  char row[64];
  std::snprintf(row, sizeof row, "%g cm, %g°", position_m * 100, angle_deg);
  return row;
}

core::RecognitionOptions Declaring(const core::SceneRecognizer& recognizer, double position_m,
                                   double angle_deg) {
  core::RecognitionOptions options;
  core::RecognitionParameters parameters = recognizer.model().parameters;
  parameters.detector_noise = {position_m, angle_deg};
  options.parameters = parameters;
  return options;
}

// An axis the object's shape shows a turn about: any for an asymmetric
// object, one across the axis of an axially symmetric one; none for a sphere.
std::optional<Eigen::Vector3d> VisibleTurnAxis(const core::SceneModel& model,
                                               const core::ObjectObservation& object,
                                               std::mt19937& rng) {
  for (const core::SceneObject& o : model.objects) {
    if (o.type != object.type) continue;
    switch (o.symmetry.symmetry) {
      case core::Symmetry::kNone:
        return testing::RandomUnitVector(rng);
      case core::Symmetry::kAxial: {
        const Eigen::Vector3d axis = object.pose.linear() * o.symmetry.axis;
        return axis.cross(testing::RandomUnitVector(rng)).normalized();
      }
      case core::Symmetry::kSpherical:
        return std::nullopt;
    }
  }
  return testing::RandomUnitVector(rng);
}

void Measure(const Category& category, const std::string& topology,
             const core::SceneRecognizer& recognizer, const core::SceneRecognizer& complete,
             int snapshots, int draws, bool declared, uint64_t seed, Table& noisy, Table& wrong) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  // Snapshots that hold every object of the category, so a perfect answer
  // is 1.0 (one with an object missing scores the share present).
  std::set<std::pair<std::string, std::string>> objects;
  for (const auto& s : category.snapshots) {
    for (const auto& o : s.objects) objects.insert({o.type, o.id});
  }
  std::vector<const core::Snapshot*> complete_snapshots;
  for (const auto& s : category.snapshots) {
    if (s.objects.size() == objects.size()) complete_snapshots.push_back(&s);
  }
  const int total = static_cast<int>(complete_snapshots.size());
  const int used = std::min(snapshots, total);
  for (int k = 0; k < used; ++k) {
    const auto& own = complete_snapshots[static_cast<size_t>(k * total / used)]->objects;
    noisy["none"][topology].Add(BestConfidence(recognizer, own, {}));
    for (int d = 0; d < draws; ++d) {
      std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
      std::uniform_real_distribution<double> shift(-20.0, 20.0);
      noisy["rigid move"][topology].Add(BestConfidence(
          recognizer,
          testing::RigidlyMoved(own, yaw(rng), Eigen::Vector3d(shift(rng), shift(rng), 0.0)), {}));
      for (double p : kPositionSigmas) {
        for (double a : kAngleSigmas) {
          const auto query = testing::WithDetectorNoise(own, p, a, rng);
          noisy[NoiseRow(p, a)][topology].Add(
              BestConfidence(recognizer, query,
                             declared ? Declaring(recognizer, p, a) : core::RecognitionOptions{}));
        }
      }
      // One object off its place; with --declared, under the noise of the
      // middle row as well.
      std::uniform_int_distribution<size_t> pick(0, own.size() - 1);
      std::uniform_real_distribution<double> distance(0.30, 0.60);
      std::uniform_real_distribution<double> turn(90.0 * kDegree, 180.0 * kDegree);
      const double p = declared ? 0.03 : 0.0;
      const double a = declared ? 5.0 : 0.0;
      const core::RecognitionOptions options =
          declared ? Declaring(recognizer, p, a) : core::RecognitionOptions{};
      for (const bool moved : {true, false}) {
        const size_t victim = pick(rng);
        auto query = own;
        if (moved) {
          query[victim].pose = testing::Displaced(query[victim].pose, distance(rng), rng);
        } else {
          const auto axis = VisibleTurnAxis(recognizer.model(), query[victim], rng);
          if (!axis) continue;
          query[victim].pose = testing::Turned(query[victim].pose, turn(rng), *axis);
        }
        if (declared) query = testing::WithDetectorNoise(query, p, a, rng);
        core::SceneInstance best;
        const bool matched = BestConfidence(recognizer, query, options, &best) > 0.0 &&
                             Matches(best, static_cast<int>(victim));
        wrong[moved ? "displaced 30-60 cm: matched %" : "turned 90-180°: matched %"][topology].Add(
            matched ? 100.0 : 0.0);
      }
    }
  }
  // The learning's own kind of wrong arrangement, drawn afresh.
  const core::Tracks tracks = core::MakeTracks(category.snapshots);
  core::TestSetOptions test_options;
  test_options.invalid_target = 200;
  test_options.valid_target = 0;
  test_options.seed = seed + 7;
  const core::TestSet set = core::GenerateTestSet(tracks, complete, test_options, 1);
  for (const core::TestConfiguration& c : set.invalid) {
    const double confidence = BestConfidence(recognizer, c.objects, {});
    wrong["invalid test sets: accepted %"][topology].Add(confidence >= 0.99 ? 100.0 : 0.0);
    wrong["invalid test sets: mean confidence"][topology].Add(confidence);
  }
}

void Print(const char* title, const Table& table, const std::vector<std::string>& topologies,
           const std::vector<std::string>& order) {
  std::printf("\n%s\n\n| row |", title);
  for (const auto& t : topologies) std::printf(" %s |", t.c_str());
  std::printf("\n|---|");
  for (size_t i = 0; i < topologies.size(); ++i) std::printf("---:|");
  std::printf("\n");
  for (const auto& row : order) {
    auto it = table.find(row);
    if (it == table.end()) continue;
    std::printf("| %s |", row.c_str());
    for (const auto& t : topologies) {
      auto cell = it->second.find(t);
      if (cell == it->second.end()) {
        std::printf(" |");
      } else {
        std::printf(" %.3f (%d) |", cell->second.value(), cell->second.n);
      }
    }
    std::printf("\n");
  }
}

int Main(int argc, char** argv) {
  CLI::App app{"Recognition under detector noise, and wrong arrangements, on the shared data"};
  int snapshots = 12;
  int draws = 3;
  uint64_t seed = 1;
  bool declared = false;
  bool per_category = false;
  std::vector<std::string> only;
  std::vector<std::string> topologies = {"star", "complete", "default"};
  app.add_option("--snapshots", snapshots, "own snapshots per category, evenly spaced");
  app.add_option("--draws", draws, "noise draws per snapshot and row");
  app.add_option("--seed", seed, "seed of every draw");
  app.add_flag("--declared", declared, "queries declare the noise they were made with");
  app.add_flag("--per-category", per_category, "a table per category as well");
  app.add_option("--category", only, "only these categories (repeatable)");
  app.add_option("--topology", topologies, "star, complete, default (repeatable)");
  CLI11_PARSE(app, argc, argv);

  const auto data = FindDataOrExplain("robustness_bench");
  if (!data) return 0;
  std::vector<std::string> rows = {"none", "rigid move"};
  for (double p : kPositionSigmas) {
    for (double a : kAngleSigmas) rows.push_back(NoiseRow(p, a));
  }
  const std::vector<std::string> wrong_rows = {
      "displaced 30-60 cm: matched %", "turned 90-180°: matched %", "invalid test sets: accepted %",
      "invalid test sets: mean confidence"};
  Table noisy, wrong;
  for (const Category& category : LoadAllCategories(*data)) {
    if (!only.empty() && std::find(only.begin(), only.end(), category.name) == only.end()) continue;
    const core::LearnResult complete = LearnOrThrow(category, core::TopologyStrategy::kComplete);
    const core::SceneRecognizer complete_recognizer(complete.model());
    Table category_noisy, category_wrong;
    for (const std::string& topology : topologies) {
      const core::TopologyStrategy strategy = topology == "star" ? core::TopologyStrategy::kStar
                                              : topology == "complete"
                                                  ? core::TopologyStrategy::kComplete
                                                  : core::TopologyStrategy::kOptimized;
      const core::LearnResult learned = strategy == core::TopologyStrategy::kComplete
                                            ? complete
                                            : LearnOrThrow(category, strategy);
      const core::SceneRecognizer recognizer(learned.model());
      Measure(category, topology, recognizer, complete_recognizer, snapshots, draws, declared, seed,
              category_noisy, category_wrong);
    }
    for (const auto& [row, cells] : category_noisy) {
      for (const auto& [t, m] : cells) {
        noisy[row][t].sum += m.sum;
        noisy[row][t].n += m.n;
      }
    }
    for (const auto& [row, cells] : category_wrong) {
      for (const auto& [t, m] : cells) {
        wrong[row][t].sum += m.sum;
        wrong[row][t].n += m.n;
      }
    }
    if (per_category) {
      Print(("### " + category.name + ": mean own confidence (queries)").c_str(), category_noisy,
            topologies, rows);
      Print(("### " + category.name + ": wrong arrangements (queries)").c_str(), category_wrong,
            topologies, wrong_rows);
    }
    std::fflush(stdout);
  }
  Print(declared ? "## All categories: mean own confidence, noise declared (queries)"
                 : "## All categories: mean own confidence (queries)",
        noisy, topologies, rows);
  Print(declared ? "## All categories: wrong arrangements, 3 cm / 5° declared and applied (queries)"
                 : "## All categories: wrong arrangements (queries)",
        wrong, topologies, wrong_rows);
  return 0;
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) { return sightline::bench::Main(argc, argv); }
