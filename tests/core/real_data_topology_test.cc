// Relation topology selection on the demonstrations recorded on the real
// robot (../shared/data): the acceptance tests of the topology issue.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "core/ism_tree_builder.h"
#include "core/learner.h"
#include "core/topology_selection/topology_selection.h"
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
  // The default budget for the others; these two need more evaluations
  // than the default 55 s allow on two cores (bench/RESULTS.md).
  int max_evaluations = 2000;
};

void PrintTo(const AcceptanceCase& c, std::ostream* out) { *out << c.category; }

class OptimizedOnRealData : public ::testing::TestWithParam<AcceptanceCase> {};

// The bar: at most 5 % false positives on a test set the search did
// not see, at most half the complete topology's recognition time, both
// measured here on the same fresh configurations in one run.
TEST_P(OptimizedOnRealData, FewFalsePositivesAtLessThanHalfTheCompleteTime) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const AcceptanceCase& c = GetParam();
  const std::string& name = c.category;
  if (!Thorough() && name != "gedeck") GTEST_SKIP() << "sanitizer pass: gedeck stands for all";
  const Category category = Load(dir, c.file, name);
  LearnOptions options = Optimized(category);
  // An evaluation budget, not a clock: the same model on any machine.
  options.selection.optimizer.time_budget_s = 0;
  options.selection.optimizer.max_evaluations = c.max_evaluations;
  const LearnResult learned = Learn(name, category.snapshots, options);
  ASSERT_TRUE(learned.ok()) << learned.error().message;
  const LearnSummary& summary = learned.summary;
  EXPECT_LE(summary.false_positive_rate, 0.05) << summary.BriefReport();
  EXPECT_GE(summary.test_invalid, 50) << summary.BriefReport();

  // Time it on a third test set, beside the complete topology, in one run.
  // (Its false-positive rate is reported, not bounded: 300 invalid
  // configurations per set leave a point or two of sampling noise, and
  // Scene_Complex_A sits near 5 %.)
  const Tracks tracks = MakeTracks(category.snapshots);
  std::vector<ObjectSymmetry> symmetry;
  for (const SceneObject& o : learned.model().objects) symmetry.push_back(o.symmetry);
  const RelationTopology complete = RelationTopology::Complete(static_cast<int>(symmetry.size()));
  TestSetOptions third = options.selection.test_set;
  third.seed = options.selection.seed + 2;
  const TestSet test_set = GenerateTestSet(
      tracks, SceneRecognizer(BuildIsmTree(name, tracks, symmetry, complete, {})), third, 2);
  const TopologyEvaluator judge(name, tracks, symmetry, {}, test_set, options.selection.evaluator);
  const TopologyEvaluation chosen = judge.EvaluateOn(learned.model().topology, test_set);
  const TopologyEvaluation full = judge.EvaluateOn(complete, test_set);
  RecordProperty("third_set_false_positives", chosen.false_positives);
  EXPECT_LE(chosen.mean_work, 0.5 * full.mean_work);
  EXPECT_LE(chosen.mean_recognition_us, 0.5 * full.mean_recognition_us)
      << "chosen " << chosen.mean_recognition_us << " us, complete " << full.mean_recognition_us;
  RecordProperty("relations", static_cast<int>(learned.model().topology.relations().size()));
  RecordProperty("summary", summary.BriefReport());
}

INSTANTIATE_TEST_SUITE_P(AcceptanceCategories, OptimizedOnRealData,
                         ::testing::Values(AcceptanceCase{"story_1.json", "Gedeck_Ende", 600},
                                           AcceptanceCase{"story_1.json", "gedeck"},
                                           AcceptanceCase{"story_1.json", "Gedeck_Schrank_2"},
                                           AcceptanceCase{"story_1.json", "Spuelkorb_3"},
                                           AcceptanceCase{"scene_complex_ab.json",
                                                          "Scene_Complex_A", 3000}),
                         [](const auto& info) { return info.param.category; });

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
