// Relation topology selection on the demonstrations recorded on the real
// robot (../shared/data): the acceptance tests of the topology issue.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "core/ism_tree_builder.h"
#include "core/learner.h"
#include "core/topology_selection/constructive_start.h"
#include "core/topology_selection/pair_recognizers.h"
#include "core/topology_selection/topology_selection.h"
#include "tests/support/benchmark_queries.h"
#include "tests/support/real_data.h"
#include "tests/support/scene_data.h"

namespace sightline::core {
namespace {

using testing::LoadCategories;
using testing::LoadObjectDatabase;

// The sanitizer pass (SIGHTLINE_REAL_DATA_STRIDE > 1) runs ten times slower;
// there one category stands for all.
bool Thorough() {
  const char* env = std::getenv("SIGHTLINE_REAL_DATA_STRIDE");
  return env == nullptr || std::strtol(env, nullptr, 10) <= 1;
}

struct Category {
  std::vector<Snapshot> snapshots;
  SymmetryTable symmetries;
};

Category Load(const std::filesystem::path& dir, const std::string& file, const std::string& name) {
  auto categories = LoadCategories(dir / "demonstrations" / file);
  Category category{std::move(categories.at(name).snapshots),
                    LoadObjectDatabase(dir / "env" / "object_database.json")};
  for (const auto& [type, symmetry] : categories.at(name).symmetries)
    category.symmetries[type] = symmetry;
  return category;
}

LearnOptions Optimized(const Category& category) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kOptimized;
  options.symmetries = category.symmetries;
  options.selection.evaluator.threads = 2;
  return options;
}

struct AcceptanceCase {
  std::string file;
  std::string category;
};

void PrintTo(const AcceptanceCase& c, std::ostream* out) { *out << c.file << ":" << c.category; }

class OptimizedOnRealData : public ::testing::TestWithParam<AcceptanceCase> {};

// Issue 17's bar for the default learning: at most 3 % false positives and
// 2 % false negatives on a test set the search did not see, the complete
// topology labelling, and a search that converges within the default
// evaluation budget (a count, not a clock: the same model on any machine).
TEST_P(OptimizedOnRealData, FewFalsePositivesAndNegativesAndConverged) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const AcceptanceCase& c = GetParam();
  const std::string& name = c.category;
  if (!Thorough() && name != "gedeck") GTEST_SKIP() << "sanitizer pass: gedeck stands for all";
  const Category category = Load(dir, c.file, name);
  LearnOptions options = Optimized(category);
  options.selection.optimizer.time_budget_s = 0;
  // One thread (the model does not depend on it): this pass runs at a low
  // priority beside the other tests, where every evaluation would wait for
  // its second thread to be scheduled far longer than the thread saves.
  options.selection.evaluator.threads = 1;
  const LearnResult learned = Learn(name, category.snapshots, options);
  ASSERT_TRUE(learned.ok()) << learned.error().message;
  const LearnSummary& summary = learned.summary;
  EXPECT_LE(summary.false_positive_rate, 0.03) << summary.BriefReport();
  EXPECT_LE(summary.false_negative_rate, 0.02) << summary.BriefReport();
  EXPECT_EQ(summary.test_valid, options.selection.test_set.valid_target) << summary.BriefReport();
  EXPECT_EQ(summary.termination, "converged") << summary.BriefReport();

  // The effort beside the complete topology's on a third test set.
  const Tracks tracks = MakeTracks(category.snapshots);
  std::vector<ObjectSymmetry> symmetry;
  for (const SceneObject& o : learned.model().objects) symmetry.push_back(o.symmetry);
  const RelationTopology complete = RelationTopology::Complete(static_cast<int>(symmetry.size()));
  TestSetOptions third = options.selection.test_set;
  third.seed = options.selection.seed + 2;
  const TestSet test_set = GenerateTestSet(
      tracks, SceneRecognizer(BuildIsmTree(name, tracks, symmetry, complete, {}), /*judging=*/true),
      third, 2);
  const TopologyEvaluator judge(name, tracks, symmetry, {}, test_set, options.selection.evaluator);
  const TopologyEvaluation chosen = judge.EvaluateOn(learned.model().topology, test_set);
  const TopologyEvaluation full = judge.EvaluateOn(complete, test_set);
  EXPECT_LE(chosen.mean_work, full.mean_work);
  // Learning labels its sets pair by pair; the complete tree labelled this one.
  EXPECT_LE(chosen.FalsePositiveRate(), 0.03);
  EXPECT_LE(chosen.FalseNegativeRate(), 0.02);
  const PairRecognizers pairs(tracks, symmetry, {}, 2);
  for (const TestConfiguration& valid : test_set.valid)
    EXPECT_TRUE(pairs.AcceptsAll(valid.objects, 0.99)) << "a valid configuration";
  for (const TestConfiguration& invalid : test_set.invalid)
    EXPECT_FALSE(pairs.AcceptsAll(invalid.objects, 0.99)) << "an invalid configuration";
  // The original's drop queries of this category (story_1's): a correctly
  // placed subset has the share of the objects present as confidence, and
  // exactly the dropped objects missing. Except where a symmetric object's
  // every ISM lacks its reference: its spin cannot say where the reference
  // would be, so nothing present places it.
  const SceneModel& model = learned.model();
  const SceneRecognizer recognizer(model);
  int drop_queries = 0;
  int unplaceable = 0;
  for (const char* file : {"queries_story1.csv", "queries_gedeck.csv"}) {
    if (c.file != "story_1.json") break;
    for (const testing::BenchmarkQuery& query : testing::ReadQueries(dir / "benchmarks" / file)) {
      if (query.pattern != name || !query.variant.starts_with("drop")) continue;
      ++drop_queries;
      std::vector<bool> present(model.objects.size(), false);
      for (const ObjectObservation& o : query.objects) {
        for (size_t m = 0; m < model.objects.size(); ++m) {
          if (model.objects[m].type == o.type && model.objects[m].id == o.id) present[m] = true;
        }
      }
      size_t placeable = 0;
      for (size_t m = 0; m < model.objects.size(); ++m) {
        const bool placed_by_a_reference =
            std::any_of(model.isms.begin(), model.isms.end(), [&](const Ism& ism) {
              return present[ism.reference_object] &&
                     std::any_of(ism.members.begin(), ism.members.end(), [&](const IsmMember& e) {
                       return !e.is_sub_scene() && e.object == static_cast<int>(m);
                     });
            });
        if (present[m] &&
            (model.objects[m].symmetry.symmetry == Symmetry::kNone || placed_by_a_reference))
          ++placeable;
      }
      if (placeable < query.objects.size()) ++unplaceable;
      const auto instances = recognizer.Recognize(query.objects);
      ASSERT_FALSE(instances.empty()) << file << " query " << query.id;
      const SceneInstance& best = instances[0];
      EXPECT_NEAR(
          best.confidence,
          static_cast<double>(best.matched.size()) / static_cast<double>(model.objects.size()),
          1e-9)
          << file << " query " << query.id;
      EXPECT_GE(best.matched.size(), placeable) << file << " query " << query.id;
      EXPECT_EQ(best.matched.size() + best.missing.size(), model.objects.size());
    }
  }
  if (c.file == "story_1.json") {
    EXPECT_GT(drop_queries, 0);
  }
  RecordProperty("drop_queries", drop_queries);
  RecordProperty("drop_queries_with_an_unplaceable_object", unplaceable);
  RecordProperty("third_set_false_positives", chosen.false_positives);
  RecordProperty("third_set_false_negatives", chosen.false_negatives);
  RecordProperty("work_share_of_complete",
                 std::to_string(chosen.mean_work / std::max(1.0, full.mean_work)));
  RecordProperty("relations", static_cast<int>(learned.model().topology.relations().size()));
  RecordProperty("summary", summary.BriefReport());
}

// Every category of the shared recordings.
INSTANTIATE_TEST_SUITE_P(
    AcceptanceCategories, OptimizedOnRealData,
    ::testing::Values(AcceptanceCase{"breakfast.json", "scene_a"},
                      AcceptanceCase{"breakfast.json", "scene_b"},
                      AcceptanceCase{"office_markers.json", "office2016"},
                      AcceptanceCase{"scene_25th_may.json", "scene_a"},
                      AcceptanceCase{"scene_complex_ab.json", "Scene_Complex_A"},
                      AcceptanceCase{"scene_complex_ab.json", "Scene_Complex_B"},
                      AcceptanceCase{"smacks_coffeebox.json", "scene_smacks_coffeebox"},
                      AcceptanceCase{"story_1.json", "Gedeck_Ende"},
                      AcceptanceCase{"story_1.json", "gedeck"},
                      AcceptanceCase{"story_1.json", "Gedeck_Schrank_2"},
                      AcceptanceCase{"story_1.json", "Spuelkorb_3"},
                      AcceptanceCase{"vitalis_knaeckebrot.json", "scene_vitalis_knaeckebrot"}),
    [](const auto& info) {
      std::string file = info.param.file.substr(0, info.param.file.find('.'));
      return file + "_" + info.param.category;
    });

// Cups and plates are symmetric: a relation between one and an asymmetric
// object accepts the same whichever of the two the tree makes the
// reference, so what each relation rejects alone predicts every topology's
// false positives exactly (the constructive start relies on it).
TEST(TopologySelectionOnRealData, RelationsRejectAloneWhatTheirTreesRejectWithSymmetricObjects) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const Category category = Load(dir, "scene_complex_ab.json", "Scene_Complex_B");
  const Tracks tracks = MakeTracks(category.snapshots);
  const std::vector<ObjectSymmetry> symmetry = TrackSymmetries(tracks, category.symmetries);
  ASSERT_TRUE(std::any_of(symmetry.begin(), symmetry.end(),
                          [](const ObjectSymmetry& s) { return s.symmetry != Symmetry::kNone; }));
  const int n = static_cast<int>(tracks.objects.size());
  const TestSet set = GenerateTestSet(
      tracks,
      SceneRecognizer(BuildIsmTree("b", tracks, symmetry, RelationTopology::Complete(n), {})), {},
      2);
  ASSERT_GE(set.invalid.size(), 50u);
  const RelationRejections rejections(PairRecognizers(tracks, symmetry, {}, 2), set, 0.99, 2);
  const TopologyEvaluator recognizing("b", tracks, symmetry, {}, set,
                                      {.max_tree_height = 3, .threads = 2, .work_sample = 0});
  const auto steps = ConstructiveSequence(rejections, CoOccurringPairs(tracks));
  ASSERT_GE(steps.size(), 2u);
  for (const ConstructiveStep& step : steps) {
    const TopologyEvaluation measured = recognizing.EvaluateUnbounded(step.topology);
    EXPECT_EQ(measured.false_positives, step.predicted_false_positives)
        << step.topology.relations().size() << " relations";
    EXPECT_EQ(measured.false_negatives, rejections.FalseNegatives(step.topology));
  }
}

TEST(TopologySelectionOnRealData, SameSeedSameTopology) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const Category category = Load(dir, "story_1.json", "gedeck");
  LearnOptions options = Optimized(category);
  options.selection.optimizer.max_evaluations = 40;
  options.selection.optimizer.time_budget_s = 0;  // the evaluation budget alone: deterministic
  const LearnResult a = Learn("gedeck", category.snapshots, options);
  options.selection.evaluator.threads = 1;  // the thread count does not matter either
  const LearnResult b = Learn("gedeck", category.snapshots, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.model().topology, b.model().topology);
  EXPECT_EQ(a.summary.false_positive_rate, b.summary.false_positive_rate);
  EXPECT_EQ(a.summary.termination, "evaluation budget");
}

TEST(TopologySelectionOnRealData, HeuristicRelatesEveryObjectOnce) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const Category category = Load(dir, "story_1.json", "gedeck");
  LearnOptions options;
  options.strategy = TopologyStrategy::kHeuristic;
  options.symmetries = category.symmetries;
  const LearnResult learned = Learn("gedeck", category.snapshots, options);
  ASSERT_TRUE(learned.ok());
  EXPECT_EQ(learned.summary.relation_count, learned.summary.object_count - 1);
  EXPECT_TRUE(learned.model().topology.IsConnected());
}

}  // namespace
}  // namespace sightline::core
