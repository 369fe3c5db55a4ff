#pragma once
// Local search over relation topologies (ism.md §8.7): hill climbing,
// record-to-record travel ("record hunt") and simulated annealing, all
// minimizing a cost, under a time and an evaluation budget.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/relation_topology.h"
#include "core/topology_selection/neighbourhood.h"

namespace sightline::core {

// What the search minimizes.
class TopologyObjective {
 public:
  virtual ~TopologyObjective() = default;
  // The cost of `topology`; nullopt when it may not be chosen at all (its
  // tree is too high), which the search treats as no neighbour. When the
  // search will only take it for less than `bound`, the objective may stop
  // early and answer +infinity for a topology it has shown to cost more.
  virtual std::optional<double> Cost(const RelationTopology& topology,
                                     double bound = std::numeric_limits<double>::infinity()) = 0;
  // Distinct topologies evaluated so far.
  virtual int Evaluations() const = 0;
  // How much less than `current` (evaluated already) a neighbour must cost
  // for hill climbing to move there: differences the cost cannot resolve.
  virtual double MinGain(const RelationTopology& /*current*/) { return 0.0; }
};

enum class OptimizerKind { kHillClimbing, kRecordHunt, kSimulatedAnnealing };

struct OptimizerOptions {
  OptimizerKind kind = OptimizerKind::kHillClimbing;
  int max_neighbours = 30;  // sampled per step; -1: all
  uint64_t seed = 1;
  double time_budget_s = 0.0;  // <= 0: none
  int max_evaluations = 0;     // <= 0: none
  // Record hunt: accept a neighbour costing less than (1 + delta) times the
  // current one; delta shrinks by initial_cost_delta * decrease per move.
  double initial_cost_delta = 0.02;
  double cost_delta_decrease = 0.01;
  // Simulated annealing: T *= cooling_factor every repetitions neighbours.
  double start_temperature = 1.0;
  double end_temperature = 0.005;
  double cooling_factor = 0.85;
  int repetitions = 8;
};

struct OptimizerStep {
  int iteration = 0;  // moves made so far
  int evaluations = 0;
  double current_cost = 0.0;
  double best_cost = 0.0;
  double elapsed_s = 0.0;
};

struct OptimizationResult {
  RelationTopology best;
  double best_cost = 0.0;
  int iterations = 0;
  int evaluations = 0;
  // "converged", "cooled", "time budget", "evaluation budget" or "cancelled".
  std::string termination;
  std::vector<OptimizerStep> history;  // one per move, and the start
};

// Called after every new evaluation and every move; returning false stops
// the search, which then returns the best topology found ("cancelled").
using OptimizerObserver = std::function<bool(const OptimizerStep&)>;

OptimizationResult Optimize(TopologyObjective& objective, const RelationUniverse& universe,
                            const RelationTopology& start, const OptimizerOptions& options,
                            const OptimizerObserver& observer = {});

const char* ToString(OptimizerKind kind);

}  // namespace sightline::core
