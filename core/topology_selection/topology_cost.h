#pragma once
// The cost a topology search minimizes (ism.md §8.4): false positives and
// recognition effort, each normalized between the best and worst of the
// star and complete topologies, and the false-negative rate, in a weighted
// sum.

#include <vector>

#include "core/topology_selection/topology_evaluator.h"

namespace sightline::core {

struct CostWeights {
  // The original's launch file says 5; twice that keeps the chosen models'
  // false-positive rate on unseen configurations nearer the one the search
  // sees (measured in bench/RESULTS.md).
  double false_positives = 10.0;
  // Not in the original, which let a search trade any share of plausible
  // arrangements rejected for fewer false positives; per unit of the
  // false-negative rate on the search's valid configurations.
  double false_negatives = 10.0;
  double runtime = 1.0;
  // A topology accepting a larger share of the search's invalid
  // configurations costs more than any within it: the weights trade effort
  // against false positives only below this. Half the 3 % a deployed model
  // may have on configurations it never saw, for the sampling noise of 300.
  double max_false_positive_rate = 0.015;
  // Hill climbing moves only for a saving worth this share of the current
  // topology's effort: the 48-configuration effort sample does not resolve
  // less, and chasing such savings kept a 20-object search evaluating
  // thousands of neighbours for under 1 % each (bench/RESULTS.md).
  double min_effort_gain = 0.01;
};

class TopologyCost {
 public:
  // Bounds from the n star topologies and the complete one: false
  // positives from 0 (the complete topology, by construction) to the worst
  // star's, effort from the cheapest star's to the complete topology's.
  TopologyCost(const std::vector<TopologyEvaluation>& stars, const TopologyEvaluation& complete,
               CostWeights weights);

  // Below 0 for a tree that takes less effort than every star, raised by
  // kBeyondRate above max_false_positive_rate, +infinity
  // for a topology with more false positives than the worst star
  // or more effort than the complete topology, and for an inadmissible one.
  double operator()(const TopologyEvaluation& evaluation) const;

  // What `work` more or less effort per configuration changes the cost by.
  double EffortWorth(double work) const;

  // The fewest false positives that alone make a topology cost at least
  // `bound`, whatever its effort (INT_MAX when there is no such count).
  int FalsePositiveLimit(double bound) const;

  static constexpr double kBeyondRate = 1000.0;

  int max_false_positives() const { return max_false_positives_; }
  double min_work() const { return min_work_; }
  double max_work() const { return max_work_; }
  double min_effort_gain() const { return weights_.min_effort_gain; }

 private:
  CostWeights weights_;
  int max_false_positives_ = 0;
  int allowed_false_positives_ = 0;  // the most within max_false_positive_rate
  double min_work_ = 0.0;
  double max_work_ = 0.0;
};

}  // namespace sightline::core
