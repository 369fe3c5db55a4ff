// The search space of relation topology selection and the three searches,
// on objectives whose optimum is known by construction.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "core/topology_selection/neighbourhood.h"
#include "core/topology_selection/optimizer.h"

namespace sightline::core {
namespace {

// Every topology over n objects, as the subsets of the n(n-1)/2 relations.
std::vector<RelationTopology> AllTopologies(int n) {
  const auto pairs = RelationTopology::Complete(n).relations();
  std::vector<RelationTopology> all;
  for (unsigned mask = 0; mask < (1u << pairs.size()); ++mask) {
    std::vector<Relation> relations;
    for (size_t i = 0; i < pairs.size(); ++i) {
      if (mask >> i & 1) relations.push_back(pairs[i]);
    }
    all.emplace_back(n, std::move(relations));
  }
  return all;
}

std::vector<RelationTopology> Connected(int n) {
  std::vector<RelationTopology> connected;
  for (auto& t : AllTopologies(n)) {
    if (t.IsConnected()) connected.push_back(std::move(t));
  }
  return connected;
}

// Relations in one topology and not the other.
int Distance(const RelationTopology& a, const RelationTopology& b) {
  int d = 0;
  for (const Relation& r : a.relations()) d += b.Contains(r.a, r.b) ? 0 : 1;
  for (const Relation& r : b.relations()) d += a.Contains(r.a, r.b) ? 0 : 1;
  return d;
}

TEST(TopologySpace, ConnectedTopologiesOfThreeObjectsAreTheTriangleAndThreePaths) {
  const std::vector<RelationTopology> connected = Connected(3);
  const std::vector<RelationTopology> expected = {
      RelationTopology(3, {{0, 1}, {0, 2}}),          // path through 0
      RelationTopology(3, {{0, 1}, {1, 2}}),          // path through 1
      RelationTopology(3, {{0, 2}, {1, 2}}),          // path through 2
      RelationTopology(3, {{0, 1}, {0, 2}, {1, 2}}),  // triangle
  };
  ASSERT_EQ(connected.size(), expected.size());
  for (const auto& t : expected) {
    EXPECT_NE(std::find(connected.begin(), connected.end(), t), connected.end());
  }
}

TEST(TopologySpace, SuccessorsAreConnectedOneStepMovesInTheOriginalsOrder) {
  const RelationUniverse universe = RelationUniverse::AllPairs(4);
  for (const RelationTopology& t : Connected(4)) {
    const auto successors = Successors(t, universe);
    std::set<std::vector<Relation>> distinct;
    bool seen_growth = false;
    for (const RelationTopology& s : successors) {
      EXPECT_TRUE(s.IsConnected());
      const int size_change =
          static_cast<int>(s.relations().size()) - static_cast<int>(t.relations().size());
      // remove (-1, distance 1), add (+1, distance 1) or exchange (0, distance 2)
      EXPECT_EQ(Distance(s, t), size_change == 0 ? 2 : 1);
      // all removals come first
      if (size_change >= 0) seen_growth = true;
      if (seen_growth) {
        EXPECT_GE(size_change, 0);
      }
      distinct.insert(s.relations());
    }
    EXPECT_EQ(distinct.size(), successors.size()) << "a successor repeats";
  }
}

TEST(TopologySpace, EveryConnectedTopologyOfFourObjectsIsReachableFromAStar) {
  const RelationUniverse universe = RelationUniverse::AllPairs(4);
  const auto connected = Connected(4);
  ASSERT_EQ(connected.size(), 38u);  // connected labelled graphs on 4 vertices
  std::set<std::vector<Relation>> reached = {RelationTopology::Star(4, 0).relations()};
  std::vector<RelationTopology> frontier = {RelationTopology::Star(4, 0)};
  while (!frontier.empty()) {
    const RelationTopology t = frontier.back();
    frontier.pop_back();
    for (const RelationTopology& s : Successors(t, universe)) {
      if (reached.insert(s.relations()).second) frontier.push_back(s);
    }
  }
  EXPECT_EQ(reached.size(), connected.size());
}

TEST(TopologySpace, SuccessorsUseOnlyTheUniverse) {
  // Objects 0 and 3 were never seen together.
  RelationUniverse universe = RelationUniverse::AllPairs(4);
  std::erase(universe.relations, Relation{0, 3});
  for (const auto& s : Successors(RelationTopology::Star(4, 1), universe)) {
    EXPECT_FALSE(s.Contains(0, 3));
  }
}

TEST(TopologySpace, SamplingIsSeededKeepsOrderAndDrawsWithoutReplacement) {
  const RelationUniverse universe = RelationUniverse::AllPairs(6);
  const auto all = Successors(RelationTopology::Star(6, 0), universe);
  ASSERT_GT(all.size(), 10u);
  std::mt19937_64 a(7), b(7), c(8);
  const auto first = SampleNeighbours(all, 10, a);
  EXPECT_EQ(first, SampleNeighbours(all, 10, b));
  EXPECT_NE(first, SampleNeighbours(all, 10, c));
  ASSERT_EQ(first.size(), 10u);
  size_t position = 0;
  for (const auto& t : first) {
    const auto at = std::find(all.begin() + position, all.end(), t);
    ASSERT_NE(at, all.end()) << "not drawn from the candidates in order";
    position = at - all.begin() + 1;
  }
  std::mt19937_64 d(7);
  EXPECT_EQ(SampleNeighbours(all, -1, d).size(), all.size());
}

TEST(TopologySpace, RandomTopologiesAreConnectedAndSeeded) {
  const RelationUniverse universe = RelationUniverse::AllPairs(7);
  std::mt19937_64 a(3), b(3);
  std::set<std::vector<Relation>> distinct;
  for (int i = 0; i < 20; ++i) {
    const RelationTopology t = RandomConnectedTopology(universe, a);
    EXPECT_TRUE(t.IsConnected());
    EXPECT_EQ(t, RandomConnectedTopology(universe, b));
    distinct.insert(t.relations());
  }
  EXPECT_GT(distinct.size(), 10u);
}

// Cost = relations differing from a hidden target: the target is the only
// optimum (cost 0). Topologies with `forbidden` are inadmissible. With a
// wiggle, each relation adds up to that much again, so exchanging one
// relation for another can save a little without coming nearer.
class DistanceToTarget : public TopologyObjective {
 public:
  explicit DistanceToTarget(RelationTopology target, std::optional<Relation> forbidden = {},
                            double wiggle = 0.0, double min_gain = 0.0)
      : target_(std::move(target)), forbidden_(forbidden), wiggle_(wiggle), min_gain_(min_gain) {}
  std::optional<double> Cost(const RelationTopology& t, double) override {
    seen_.insert(t.relations());
    if (forbidden_ && t.Contains(forbidden_->a, forbidden_->b)) return std::nullopt;
    double wiggle = 0.0;
    for (const Relation& r : t.relations()) wiggle += wiggle_ * ((r.a * 7 + r.b * 3) % 5) / 4.0;
    return Distance(t, target_) + wiggle;
  }
  int Evaluations() const override { return static_cast<int>(seen_.size()); }
  double MinGain(const RelationTopology&) override { return min_gain_; }

 private:
  RelationTopology target_;
  std::optional<Relation> forbidden_;
  double wiggle_ = 0.0;
  double min_gain_ = 0.0;
  std::set<std::vector<Relation>> seen_;
};

const RelationTopology kTarget(6, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {0, 5}, {1, 4}});

TEST(TopologySearch, HillClimbingReachesTheKnownOptimum) {
  DistanceToTarget objective(kTarget);
  OptimizerOptions options;
  options.kind = OptimizerKind::kHillClimbing;
  options.max_neighbours = 8;
  const auto result =
      Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 0), options);
  EXPECT_EQ(result.best, kTarget);
  EXPECT_EQ(result.best_cost, 0.0);
  EXPECT_EQ(result.termination, "converged");
  // Each move is an improvement.
  for (size_t i = 1; i < result.history.size(); ++i) {
    EXPECT_LT(result.history[i].current_cost, result.history[i - 1].current_cost);
  }
}

TEST(TopologySearch, HillClimbingMovesOnlyForTheObjectivesLeastGain) {
  auto climb = [](double min_gain) {
    DistanceToTarget objective(kTarget, {}, /*wiggle=*/0.05, min_gain);
    OptimizerOptions options;
    options.kind = OptimizerKind::kHillClimbing;
    options.max_neighbours = 8;
    return Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 0),
                    options);
  };
  auto least_gain = [](const OptimizationResult& result) {
    double least = std::numeric_limits<double>::infinity();
    for (size_t i = 1; i < result.history.size(); ++i)
      least = std::min(least, result.history[i - 1].current_cost - result.history[i].current_cost);
    return least;
  };
  // Without a least gain the climb also takes savings of the wiggle alone.
  const OptimizationResult eager = climb(0.0);
  EXPECT_LT(least_gain(eager), 0.5);
  const OptimizationResult patient = climb(0.5);
  EXPECT_GE(least_gain(patient), 0.5);
  EXPECT_EQ(patient.termination, "converged");
  EXPECT_EQ(patient.best, kTarget);  // every step nearer gains a whole relation
  EXPECT_LT(patient.history.size(), eager.history.size());
}

TEST(TopologySearch, SimulatedAnnealingReachesTheKnownOptimum) {
  DistanceToTarget objective(kTarget);
  OptimizerOptions options;
  options.kind = OptimizerKind::kSimulatedAnnealing;
  options.max_neighbours = 8;
  options.start_temperature = 2.0;
  options.end_temperature = 0.01;
  options.cooling_factor = 0.9;
  const auto result =
      Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Complete(6), options);
  EXPECT_EQ(result.best, kTarget);
  EXPECT_EQ(result.best_cost, 0.0);
  EXPECT_EQ(result.termination, "cooled");
  // Annealing accepts worse topologies on the way.
  bool went_uphill = false;
  for (size_t i = 1; i < result.history.size(); ++i) {
    went_uphill |= result.history[i].current_cost > result.history[i - 1].current_cost;
  }
  EXPECT_TRUE(went_uphill);
}

TEST(TopologySearch, RecordHuntReachesTheKnownOptimum) {
  DistanceToTarget objective(kTarget);
  OptimizerOptions options;
  options.kind = OptimizerKind::kRecordHunt;
  options.max_neighbours = 8;
  const auto result =
      Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 3), options);
  EXPECT_EQ(result.best, kTarget);
  EXPECT_EQ(result.termination, "converged");
}

TEST(TopologySearch, SameSeedSameSearchOtherSeedOtherPath) {
  auto run = [](uint64_t seed) {
    DistanceToTarget objective(kTarget);
    OptimizerOptions options;
    options.kind = OptimizerKind::kSimulatedAnnealing;
    options.max_neighbours = 5;
    options.seed = seed;
    return Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 0),
                    options);
  };
  const auto a = run(11);
  const auto b = run(11);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i)
    EXPECT_EQ(a.history[i].current_cost, b.history[i].current_cost);
  EXPECT_EQ(a.best, b.best);
  const auto c = run(12);
  bool differs = c.history.size() != a.history.size();
  for (size_t i = 0; !differs && i < a.history.size(); ++i)
    differs = a.history[i].current_cost != c.history[i].current_cost;
  EXPECT_TRUE(differs);
}

TEST(TopologySearch, InadmissibleNeighboursAreNeverChosen) {
  DistanceToTarget objective(kTarget, Relation{1, 4});  // the target itself is inadmissible
  OptimizerOptions options;
  options.kind = OptimizerKind::kHillClimbing;
  const auto result =
      Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 0), options);
  EXPECT_FALSE(result.best.Contains(1, 4));
  EXPECT_EQ(result.best_cost, 1.0);  // the target without {1, 4}
}

TEST(TopologySearch, StopsAtTheEvaluationBudgetWithTheBestSoFar) {
  DistanceToTarget objective(kTarget);
  OptimizerOptions options;
  options.kind = OptimizerKind::kHillClimbing;
  options.max_neighbours = -1;
  options.max_evaluations = 40;
  const auto result =
      Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 0), options);
  EXPECT_EQ(result.termination, "evaluation budget");
  EXPECT_LE(result.evaluations, 40);
  EXPECT_GT(result.best_cost, 0.0);
  EXPECT_LT(result.best_cost, Distance(RelationTopology::Star(6, 0), kTarget));
}

TEST(TopologySearch, AnObserverCanCancel) {
  DistanceToTarget objective(kTarget);
  OptimizerOptions options;
  int calls = 0;
  const auto result =
      Optimize(objective, RelationUniverse::AllPairs(6), RelationTopology::Star(6, 0), options,
               [&](const OptimizerStep&) { return ++calls < 5; });
  EXPECT_EQ(result.termination, "cancelled");
  EXPECT_EQ(calls, 5);
}

}  // namespace
}  // namespace sightline::core
