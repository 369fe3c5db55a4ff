// Test sets, evaluation, cost and the whole selection on a synthetic scene
// where the answer is known: B and C slide together along the table, far
// from A, so a star around A accepts B and C from different moments (false
// positives) and one relation between B and C rejects them.

#include "core/topology_selection/topology_selection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/heuristic_trainer.h"
#include "core/ism_tree_builder.h"
#include "core/learner.h"
#include "core/topology_selection/constructive_start.h"
#include "core/topology_selection/pair_recognizers.h"
#include "tests/core/synthetic_scene.h"

namespace sightline::core {
namespace {

using testing::Object;

std::vector<Snapshot> SlidingPair(int count = 21) {
  std::vector<Snapshot> snapshots;
  for (int k = 0; k < count; ++k) {
    const double slide = 0.6 * k / (count - 1);
    Snapshot s;
    s.objects = {Object("A", {0.0, 0.0, 0.0}), Object("B", {0.3 + slide, 0.0, 0.0}, 0.3),
                 Object("C", {0.3 + slide, 0.25, 0.0}, -0.2), Object("D", {0.0, -0.3, 0.0}, 1.0)};
    snapshots.push_back(std::move(s));
  }
  return snapshots;
}

struct Scene {
  Tracks tracks = MakeTracks(SlidingPair());
  std::vector<ObjectSymmetry> symmetry = std::vector<ObjectSymmetry>(4);
  int n = 4;
  int a = tracks.Find("A", "1"), b = tracks.Find("B", "1"), c = tracks.Find("C", "1");
  SceneRecognizer Recognizer(const RelationTopology& t) const {
    return SceneRecognizer(BuildIsmTree("slide", tracks, symmetry, t, {}));
  }
};

bool SameConfigurations(const std::vector<TestConfiguration>& x,
                        const std::vector<TestConfiguration>& y) {
  if (x.size() != y.size()) return false;
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i].objects.size() != y[i].objects.size()) return false;
    for (size_t j = 0; j < x[i].objects.size(); ++j) {
      if (!x[i].objects[j].pose.isApprox(y[i].objects[j].pose, 1e-12)) return false;
    }
  }
  return true;
}

TEST(TestSet, IsLabelledByTheCompleteTopologyAndReproducible) {
  const Scene scene;
  const SceneRecognizer complete = scene.Recognizer(RelationTopology::Complete(scene.n));
  TestSetOptions options;
  options.invalid_target = 30;
  options.valid_target = 10;
  const TestSet set = GenerateTestSet(scene.tracks, complete, options, 1);
  ASSERT_EQ(set.invalid.size(), 30u);
  ASSERT_EQ(set.valid.size(), 10u);
  // Labelled by learning's judge (in or out, RecognitionOptions::graded).
  long long work = 0;
  RecognitionOptions judge;
  judge.graded = false;
  for (const auto& c : set.invalid) {
    const auto found = complete.Recognize(c.objects, judge);
    EXPECT_TRUE(found.empty() || found[0].confidence < 0.99);
    EXPECT_FALSE(Accepts(complete, c.objects, 0.99, work));
  }
  for (const auto& c : set.valid) {
    EXPECT_GE(complete.Recognize(c.objects, judge).at(0).confidence, 0.99);
    EXPECT_TRUE(Accepts(complete, c.objects, 0.99, work));
  }
  EXPECT_GT(work, 0);
  // The reference object stands where it was demonstrated.
  for (const auto& c : set.invalid) {
    const auto& placed = c.objects[c.reference_object].pose;
    bool demonstrated = false;
    for (const auto& pose : scene.tracks.poses[c.reference_object])
      demonstrated |= pose && pose->isApprox(placed, 1e-12);
    EXPECT_TRUE(demonstrated);
  }

  const TestSet again = GenerateTestSet(scene.tracks, complete, options, 2);  // other thread count
  EXPECT_TRUE(SameConfigurations(set.invalid, again.invalid));
  EXPECT_TRUE(SameConfigurations(set.valid, again.valid));
  EXPECT_EQ(set.draws, again.draws);
  options.seed = 2;
  EXPECT_FALSE(
      SameConfigurations(set.invalid, GenerateTestSet(scene.tracks, complete, options, 1).invalid));
}

// Learning labels its sets pair by pair: the same sets as the complete
// topology's recognition gives, and configurations missing an object or
// holding two never seen together are invalid as they are for it.
TEST(TestSet, PairsLabelAsTheCompleteTopologyDoes) {
  const Scene scene;
  const SceneRecognizer complete = scene.Recognizer(RelationTopology::Complete(scene.n));
  const PairRecognizers pairs(scene.tracks, scene.symmetry, {}, 2);
  EXPECT_EQ(pairs.pairs().size(), 6u);
  TestSetOptions options;
  options.invalid_target = 60;
  options.valid_target = 20;
  const TestSet by_tree = GenerateTestSet(scene.tracks, complete, options, 2);
  const TestSet by_pairs = GenerateTestSet(
      scene.tracks,
      [&](const std::vector<ObjectObservation>& objects) {
        return pairs.AcceptsAll(objects, 0.99);
      },
      options, 2);
  ASSERT_EQ(by_tree.invalid.size(), 60u);
  EXPECT_TRUE(SameConfigurations(by_tree.invalid, by_pairs.invalid));
  EXPECT_TRUE(SameConfigurations(by_tree.valid, by_pairs.valid));
  EXPECT_EQ(by_tree.draws, by_pairs.draws);

  long long work = 0;
  std::vector<ObjectObservation> missing = by_tree.valid.at(0).objects;
  missing.pop_back();
  EXPECT_FALSE(pairs.AcceptsAll(missing, 0.99));
  EXPECT_FALSE(Accepts(complete, missing, 0.99, work));

  // B and C never seen together: no pair vouches for them, nor does the tree.
  std::vector<Snapshot> apart = SlidingPair();
  for (size_t t = 0; t < apart.size(); ++t)
    apart[t].objects.erase(apart[t].objects.begin() + (t % 2 ? 1 : 2));
  const Tracks split = MakeTracks(apart);
  const PairRecognizers split_pairs(split, std::vector<ObjectSymmetry>(4), {}, 1);
  EXPECT_EQ(split_pairs.pairs().size(), 5u);
  const std::vector<ObjectObservation> all = SlidingPair().front().objects;
  EXPECT_FALSE(split_pairs.AcceptsAll(all, 0.99));
  EXPECT_FALSE(Accepts(SceneRecognizer(BuildIsmTree("split", split, std::vector<ObjectSymmetry>(4),
                                                    RelationTopology::Complete(4), {})),
                       all, 0.99, work));
}

TEST(TestSet, StopsAtTheDrawLimitWhenNothingIsInvalid) {
  // A rigid scene: every configuration is a demonstrated one.
  const Tracks tracks = MakeTracks(testing::Jittered(
      {Object("A", {0, 0, 0}), Object("B", {0.3, 0, 0}), Object("C", {0, 0.3, 0})}, 5, 0.0));
  const SceneRecognizer complete(BuildIsmTree("rigid", tracks, std::vector<ObjectSymmetry>(3),
                                              RelationTopology::Complete(3), {}));
  TestSetOptions options;
  options.max_draws = 50;
  const TestSet set = GenerateTestSet(tracks, complete, options, 1);
  EXPECT_TRUE(set.invalid.empty());
  EXPECT_EQ(set.draws, 50);
  // 50 drawn, then the 5 demonstrations: fewer than the 100 asked for.
  EXPECT_EQ(set.valid.size(), 55u);
  EXPECT_EQ(set.demonstrated, 5);
}

TEST(TestSet, ScatteredArrangementsMoveHalfTheObjectsAwayHorizontally) {
  Scene scene;
  const SceneRecognizer complete = scene.Recognizer(RelationTopology::Complete(scene.n));
  const TestSet set = GenerateTestSet(scene.tracks, complete, TestSetOptions{}, 1);
  ASSERT_FALSE(set.valid.empty());
  const std::vector<TestConfiguration> scattered = ScatteredConfigurations(set, 10, 7);
  ASSERT_EQ(scattered.size(), 10u);
  for (size_t i = 0; i < scattered.size(); ++i) {
    const TestConfiguration& source = set.valid[i % set.valid.size()];
    int moved = 0;
    for (size_t j = 0; j < source.objects.size(); ++j) {
      const Eigen::Vector3d shift =
          scattered[i].objects[j].pose.translation() - source.objects[j].pose.translation();
      if (shift.norm() < 1e-12) continue;
      ++moved;
      EXPECT_NEAR(shift.z(), 0.0, 1e-12);
      EXPECT_GE(shift.norm(), 0.3);
      EXPECT_LE(shift.norm(), 1.0);
      // Turned about the vertical only: the up axis stays where it was.
      EXPECT_TRUE((scattered[i].objects[j].pose.linear() * Eigen::Vector3d::UnitZ())
                      .isApprox(source.objects[j].pose.linear() * Eigen::Vector3d::UnitZ(), 1e-9));
    }
    EXPECT_EQ(moved, 2) << "half of the four objects";
    // Not the scene any more: the complete topology rejects it.
    EXPECT_TRUE(complete.Recognize(scattered[i].objects).empty() ||
                complete.Recognize(scattered[i].objects)[0].confidence < 0.99);
  }
  EXPECT_TRUE(SameConfigurations(scattered, ScatteredConfigurations(set, 10, 7)));
  EXPECT_FALSE(SameConfigurations(scattered, ScatteredConfigurations(set, 10, 8)));
  EXPECT_TRUE(ScatteredConfigurations(TestSet{}, 10, 7).empty());
}

// B, C and D wander independently: a drawn mixture is valid only by chance,
// so drawing gives up early and the demonstrations fill the valid set.
TEST(TestSet, DemonstrationsStandInWhereValidMixturesAreTooRare) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> wander(-5.0, 5.0);
  std::vector<Snapshot> snapshots;
  for (int t = 0; t < 200; ++t) {
    Snapshot s;
    s.objects = {Object("A", {0, 0, 0}),
                 Object("B", {wander(rng), 10.0 + wander(rng), 0}, wander(rng)),
                 Object("C", {10.0 + wander(rng), wander(rng), 0}, wander(rng)),
                 Object("D", {-10.0 + wander(rng), wander(rng), 0}, wander(rng))};
    snapshots.push_back(std::move(s));
  }
  const Tracks tracks = MakeTracks(snapshots);
  const SceneRecognizer complete(BuildIsmTree("wander", tracks, std::vector<ObjectSymmetry>(4),
                                              RelationTopology::Complete(4), {}));
  TestSetOptions options;
  options.invalid_target = 200;
  const TestSet set = GenerateTestSet(tracks, complete, options, 2);
  EXPECT_EQ(set.invalid.size(), 200u);
  EXPECT_GE(set.draws, 1000);
  EXPECT_LT(set.draws, options.max_draws);
  ASSERT_EQ(set.valid.size(), 100u);
  EXPECT_GE(set.demonstrated, 90);
  long long work = 0;
  for (const TestConfiguration& valid : set.valid)
    EXPECT_TRUE(Accepts(complete, valid.objects, 0.99, work));
}

class Evaluation : public ::testing::Test {
 protected:
  Scene scene;
  TopologyEvaluator evaluator{
      "slide",
      scene.tracks,
      scene.symmetry,
      {},
      GenerateTestSet(scene.tracks, scene.Recognizer(RelationTopology::Complete(4)),
                      TestSetOptions{.invalid_target = 40, .valid_target = 10}, 1),
      EvaluatorOptions{.max_tree_height = 3, .threads = 2}};
};

TEST_F(Evaluation, CountsFalsePositivesAndMemoizes) {
  const auto star = evaluator.Evaluate(RelationTopology::Star(4, scene.a));
  const auto complete = evaluator.EvaluateUnbounded(RelationTopology::Complete(4));
  EXPECT_EQ(complete.false_positives, 0);  // by construction
  EXPECT_GT(star.false_positives, 10);
  EXPECT_EQ(star.invalid_count, 40);
  EXPECT_GT(star.mean_work, 0.0);
  EXPECT_LT(star.mean_work, complete.mean_work);
  EXPECT_GT(star.mean_recognition_us, 0.0);

  std::vector<Relation> with_pair = RelationTopology::Star(4, scene.a).relations();
  with_pair.push_back({scene.b, scene.c});
  const auto paired = evaluator.Evaluate(RelationTopology(4, with_pair));
  EXPECT_LT(paired.false_positives, star.false_positives / 4);

  EXPECT_EQ(evaluator.evaluations(), 2);
  const auto again = evaluator.Evaluate(RelationTopology::Star(4, scene.a));
  EXPECT_EQ(evaluator.evaluations(), 2);
  EXPECT_EQ(again.false_positives, star.false_positives);
  EXPECT_EQ(again.mean_work, star.mean_work);
}

TEST_F(Evaluation, TheEffortAlsoCountsScatteredArrangements) {
  const TestSet set = GenerateTestSet(scene.tracks, scene.Recognizer(RelationTopology::Complete(4)),
                                      TestSetOptions{.invalid_target = 40, .valid_target = 10}, 1);
  auto effort = [&](int scattered) {
    TopologyEvaluator judge("slide", scene.tracks, scene.symmetry, {}, set,
                            EvaluatorOptions{.threads = 1, .scattered_sample = scattered});
    return judge.Evaluate(RelationTopology::Complete(4));
  };
  const TopologyEvaluation without = effort(0);
  const TopologyEvaluation with = effort(16);
  EXPECT_EQ(with.mean_work, evaluator.Evaluate(RelationTopology::Complete(4)).mean_work);
  EXPECT_NE(with.mean_work, without.mean_work);
  // Counting is unchanged: scattered arrangements only enter the effort.
  EXPECT_EQ(with.false_positives, without.false_positives);
  EXPECT_EQ(with.false_negatives, without.false_negatives);
}

TEST_F(Evaluation, FreshSetsCountFalseNegativesToo) {
  const TestSet fresh =
      GenerateTestSet(scene.tracks, scene.Recognizer(RelationTopology::Complete(4)),
                      TestSetOptions{.invalid_target = 20, .seed = 9}, 1);
  const auto e = evaluator.EvaluateOn(RelationTopology::Complete(4), fresh);
  EXPECT_EQ(e.false_negatives, 0);
  EXPECT_EQ(e.valid_count, static_cast<int>(fresh.valid.size()));
  EXPECT_EQ(e.FalseNegativeRate(), 0.0);
  EXPECT_EQ(evaluator.evaluations(), 0) << "fresh-set evaluations are not memoized";
}

TEST_F(Evaluation, TreesAboveTheHeightBoundAreInadmissible) {
  TopologyEvaluator low("slide", scene.tracks, scene.symmetry, {}, evaluator.test_set(),
                        EvaluatorOptions{.max_tree_height = 1});
  EXPECT_TRUE(low.Evaluate(RelationTopology::Star(4, 0)).admissible);
  const auto path = low.Evaluate(RelationTopology(4, {{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_FALSE(path.admissible);
  EXPECT_GT(path.tree_height, 1);
}

TEST_F(Evaluation, CostIsNormalizedBetweenStarsAndComplete) {
  std::vector<TopologyEvaluation> stars;
  for (int i = 0; i < 4; ++i) stars.push_back(evaluator.Evaluate(RelationTopology::Star(4, i)));
  const auto complete = evaluator.EvaluateUnbounded(RelationTopology::Complete(4));
  const TopologyCost cost(stars, complete,
                          CostWeights{.false_positives = 5, .false_negatives = 20, .runtime = 1});
  int worst = 0;
  for (const auto& s : stars) worst = std::max(worst, s.false_positives);
  EXPECT_EQ(cost.max_false_positives(), worst);
  EXPECT_DOUBLE_EQ(cost(complete), 1.0);  // no false positives, the most effort
  // Within 1.5 % of the invalid configurations accepted, the weighted sum;
  // beyond, the same raised above anything within.
  const int allowed = static_cast<int>(0.015 * stars[0].invalid_count);
  for (const auto& s : stars) {
    EXPECT_NEAR(cost(s),
                (s.false_positives > allowed ? TopologyCost::kBeyondRate : 0.0) +
                    5.0 * s.false_positives / worst + 20.0 * s.FalseNegativeRate() +
                    (s.mean_work - cost.min_work()) / (cost.max_work() - cost.min_work()),
                1e-12);
  }
  TopologyEvaluation at_limit = complete;
  at_limit.false_positives = allowed;
  TopologyEvaluation beyond = at_limit;
  beyond.false_positives = allowed + 1;
  EXPECT_LT(cost(at_limit), 1.0 + 5.0 * allowed / worst + 1e-12);
  EXPECT_GT(cost(beyond), TopologyCost::kBeyondRate);
  // A search holding a topology within the limit drops a candidate at the
  // first false positive beyond it.
  EXPECT_EQ(cost.FalsePositiveLimit(cost(at_limit)), allowed + 1);
  // Rejecting valid configurations costs by the share rejected.
  ASSERT_GT(stars[0].valid_count, 0);
  TopologyEvaluation rejecting = stars[0];
  rejecting.false_negatives += 2;
  EXPECT_NEAR(cost(rejecting) - cost(stars[0]), 20.0 * 2 / stars[0].valid_count, 1e-12);
  TopologyEvaluation worse = stars[0];
  worse.false_positives = worst + 1;
  EXPECT_TRUE(std::isinf(cost(worse)));
  TopologyEvaluation slower = complete;
  slower.mean_work *= 1.01;
  EXPECT_TRUE(std::isinf(cost(slower)));
  TopologyEvaluation high = stars[0];
  high.admissible = false;
  EXPECT_TRUE(std::isinf(cost(high)));

  // Degenerate bounds (all topologies alike) give finite costs, not NaN.
  const TopologyCost flat({complete}, complete, {});
  EXPECT_EQ(flat(complete), 0.0);
}

// The constructive start predicts a topology's false positives from what
// each relation rejects alone; that holds because every relation is checked
// between its own two objects wherever the tree puts it.
TEST_F(Evaluation, TheConstructiveSequencePredictsItsFalsePositives) {
  ASSERT_NE(evaluator.rejections(), nullptr);
  const std::vector<ConstructiveStep> steps =
      ConstructiveSequence(*evaluator.rejections(), RelationUniverse::AllPairs(4));
  // Recognizing every configuration counts what the rejections predict.
  TopologyEvaluator recognizing("slide", scene.tracks, scene.symmetry, {}, evaluator.test_set(),
                                EvaluatorOptions{.threads = 2, .work_sample = 0});
  ASSERT_FALSE(steps.empty());
  EXPECT_EQ(steps[0].topology.relations().size(), 3u);
  EXPECT_TRUE(steps[0].topology.IsConnected());
  // The tree of the most rejecting relations holds the B-C relation, which
  // rejects what the star around A accepts.
  EXPECT_TRUE(steps[0].topology.Contains(scene.b, scene.c));
  EXPECT_GT(evaluator.Evaluate(RelationTopology::Star(4, scene.a)).false_positives, 0);
  EXPECT_EQ(steps.back().predicted_false_positives, 0);
  for (size_t i = 0; i < steps.size(); ++i) {
    SCOPED_TRACE(i);
    const TopologyEvaluation measured = recognizing.EvaluateUnbounded(steps[i].topology);
    EXPECT_EQ(measured.false_positives, steps[i].predicted_false_positives);
    EXPECT_EQ(evaluator.EvaluateUnbounded(steps[i].topology).false_negatives,
              measured.false_negatives);
    if (i == 0) continue;
    EXPECT_EQ(steps[i].topology.relations().size(), steps[i - 1].topology.relations().size() + 1);
    EXPECT_LT(steps[i].predicted_false_positives, steps[i - 1].predicted_false_positives);
  }
}

TEST(TopologySelection, FindsTheRelationThatRejectsTheFalsePositives) {
  const Scene scene;
  SelectionOptions options;
  options.optimizer.kind = OptimizerKind::kHillClimbing;
  options.test_set.invalid_target = 40;
  options.evaluator.threads = 2;
  int reports = 0;
  const SelectionResult result = SelectTopology("slide", scene.tracks, scene.symmetry, {}, options,
                                                [&](const SelectionProgress& p) {
                                                  EXPECT_GE(p.fraction, 0.0);
                                                  EXPECT_LE(p.fraction, 1.0);
                                                  ++reports;
                                                  return true;
                                                });
  EXPECT_TRUE(result.topology.Contains(scene.b, scene.c));
  EXPECT_EQ(result.on_search_set.false_positives, 0);
  EXPECT_LE(result.on_fresh_set.FalsePositiveRate(), 0.05);
  EXPECT_GT(result.on_fresh_set.invalid_count, 0);
  EXPECT_LT(result.topology.relations().size(), 6u) << "cheaper than the complete topology";
  EXPECT_EQ(result.termination, "converged");
  EXPECT_GT(reports, 3);
}

TEST(TopologySelection, ObserverCancels) {
  const Scene scene;
  int calls = 0;
  const SelectionResult result =
      SelectTopology("slide", scene.tracks, scene.symmetry, {}, SelectionOptions{},
                     [&](const SelectionProgress&) { return ++calls < 3; });
  EXPECT_EQ(result.termination, "cancelled");
}

TEST(HeuristicTrainer, JoinsTheObjectsThatMoveTogether) {
  const Scene scene;
  const RelationTopology t = HeuristicTopology(scene.tracks);
  EXPECT_TRUE(t.IsConnected());
  EXPECT_EQ(t.relations().size(), 3u);
  EXPECT_TRUE(t.Contains(scene.b, scene.c));
}

TEST(HeuristicTrainer, WithoutStablePairsIsTheReferenceStar) {
  // Every pair's direction swings: no pair is admissible, the root star remains.
  std::vector<Snapshot> snapshots;
  for (int k = 0; k < 20; ++k) {
    const double angle = 0.5 + 2.0 * k;
    Snapshot s;
    s.objects = {Object("A", {0, 0, 0}),
                 Object("B", {0.4 * std::cos(angle), 0.4 * std::sin(angle), 0}),
                 Object("C", {0.4 * std::cos(angle), 0.3 * std::sin(angle), 0})};
    snapshots.push_back(s);
  }
  const Tracks tracks = MakeTracks(snapshots);
  EXPECT_EQ(HeuristicTopology(tracks), RelationTopology::Star(3, ChooseReferenceObject(tracks)));
}

TEST(LearnOptimized, SummaryReportsTheSelectionAndSameSeedSameModel) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kOptimized;
  options.selection.test_set.invalid_target = 30;
  options.selection.seed = 5;
  const LearnResult first = Learn("slide", SlidingPair(), options);
  ASSERT_TRUE(first.ok()) << first.error().message;
  const LearnSummary& s = first.summary;
  EXPECT_EQ(s.strategy, TopologyStrategy::kOptimized);
  ASSERT_TRUE(s.optimizer.has_value());
  EXPECT_EQ(*s.optimizer, OptimizerKind::kHillClimbing);
  EXPECT_GE(s.false_positive_rate, 0.0);
  EXPECT_LE(s.false_positive_rate, 0.05);
  EXPECT_GE(s.false_negative_rate, 0.0);
  EXPECT_GT(s.mean_recognition_us, 0.0);
  EXPECT_GT(s.evaluations, 4);
  EXPECT_GT(s.test_invalid, 0);
  EXPECT_EQ(s.termination, "converged");
  EXPECT_NE(s.BriefReport().find("false positives"), std::string::npos);
  // The search is a part of the learning, after drawing the test set.
  EXPECT_GT(s.search_s, 0.0);
  EXPECT_LT(s.search_s, s.duration_s);
  EXPECT_NE(s.BriefReport().find("(search "), std::string::npos) << s.BriefReport();

  const LearnResult second = Learn("slide", SlidingPair(), options);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second.model().topology, first.model().topology);
}

TEST(LearnOptimized, SelectsOnAtMostMaxSnapshotsAndBuildsFromAll) {
  LearnOptions options;
  options.selection.test_set.invalid_target = 30;
  options.selection.max_snapshots = 7;
  const LearnResult thinned = Learn("slide", SlidingPair(70), options);
  ASSERT_TRUE(thinned.ok()) << thinned.error().message;
  EXPECT_EQ(thinned.summary.snapshot_count, 70);
  EXPECT_EQ(thinned.summary.selection_snapshot_count, 7);
  EXPECT_NE(thinned.summary.BriefReport().find("selected on 7 of them"), std::string::npos)
      << thinned.summary.BriefReport();
  // Every snapshot's relation is in the model: one per snapshot and member.
  const Tracks all = MakeTracks(SlidingPair(70));
  const SceneModel reference =
      BuildIsmTree("slide", all, std::vector<ObjectSymmetry>(4), thinned.model().topology, {});
  EXPECT_EQ(thinned.summary.stored_relation_poses, reference.StoredRelationCount());

  options.selection.max_snapshots = 0;
  const LearnResult whole = Learn("slide", SlidingPair(70), options);
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(whole.summary.selection_snapshot_count, 70);
}

TEST(LearnOptimized, CancellationFailsTheLearning) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kOptimized;
  options.observer = [](const SelectionProgress& p) { return p.stage != "search"; };
  const LearnResult r = Learn("slide", SlidingPair(), options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.summary.termination, "cancelled");
}

TEST(LearnHeuristic, LearnsATreeOverAllObjects) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kHeuristic;
  const LearnResult r = Learn("slide", SlidingPair(), options);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.summary.relation_count, 3);
  EXPECT_LT(r.summary.false_positive_rate, 0.0) << "a fixed strategy is not measured";
}

}  // namespace
}  // namespace sightline::core
