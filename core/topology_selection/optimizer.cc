#include "core/topology_selection/optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

namespace sightline::core {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The state all three searches share: budgets, the best topology, history.
class Search {
 public:
  Search(TopologyObjective& objective, const RelationUniverse& universe,
         const OptimizerOptions& options, const OptimizerObserver& observer)
      : objective_(objective),
        universe_(universe),
        options_(options),
        observer_(observer),
        rng_(options.seed),
        start_(std::chrono::steady_clock::now()) {}

  // Starts at `start`; false if the budget ran out already.
  bool Begin(const RelationTopology& start) {
    current_ = start;
    current_cost_ = objective_.Cost(start).value_or(kInfinity);
    result_.best = start;
    result_.best_cost = current_cost_;
    Record();
    return !Exhausted();
  }

  // The cost of a neighbour; nullopt for an inadmissible one or when the
  // search must stop (then stopped() is true).
  std::optional<double> Cost(const RelationTopology& topology, double bound = kInfinity) {
    if (Exhausted()) return std::nullopt;
    const int before = objective_.Evaluations();
    const std::optional<double> cost = objective_.Cost(topology, bound);
    if (objective_.Evaluations() != before && !Observe()) return std::nullopt;
    return cost;
  }

  void Move(RelationTopology topology, double cost) {
    current_ = std::move(topology);
    current_cost_ = cost;
    ++result_.iterations;
    if (cost < result_.best_cost) {
      result_.best = current_;
      result_.best_cost = cost;
    }
    Record();
  }

  double MinGain() { return std::isinf(current_cost_) ? 0.0 : objective_.MinGain(current_); }

  std::vector<RelationTopology> Neighbours() {
    return SampleNeighbours(Successors(current_, universe_), options_.max_neighbours, rng_);
  }
  // Every neighbour: a sample that holds no way on does not prove there is none.
  std::vector<RelationTopology> AllNeighbours() const { return Successors(current_, universe_); }

  bool stopped() const { return !termination_.empty(); }
  const RelationTopology& current() const { return current_; }
  double current_cost() const { return current_cost_; }
  std::mt19937_64& rng() { return rng_; }

  OptimizationResult Finish(const std::string& termination) {
    result_.termination = stopped() ? termination_ : termination;
    result_.evaluations = objective_.Evaluations();
    return std::move(result_);
  }

 private:
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  OptimizerStep Step() const {
    return {result_.iterations, objective_.Evaluations(), current_cost_, result_.best_cost,
            Elapsed()};
  }

  bool Exhausted() {
    if (stopped()) return true;
    if (options_.time_budget_s > 0 && Elapsed() >= options_.time_budget_s) {
      termination_ = "time budget";
    } else if (options_.max_evaluations > 0 &&
               objective_.Evaluations() >= options_.max_evaluations) {
      termination_ = "evaluation budget";
    }
    return stopped();
  }

  bool Observe() {
    if (observer_ && !observer_(Step())) termination_ = "cancelled";
    return !stopped();
  }

  void Record() {
    result_.history.push_back(Step());
    Observe();
  }

  TopologyObjective& objective_;
  const RelationUniverse& universe_;
  const OptimizerOptions& options_;
  const OptimizerObserver& observer_;
  std::mt19937_64 rng_;
  const std::chrono::steady_clock::time_point start_;
  RelationTopology current_;
  double current_cost_ = kInfinity;
  OptimizationResult result_;
  std::string termination_;
};

// Moves to the best sampled neighbour while it is better by the
// objective's least gain. When the sample holds none, it goes through the
// whole neighbourhood in random order and moves to the first that is:
// evaluating all of them for the best would cost every step what only the
// last pass, the one showing there is none, must cost.
OptimizationResult HillClimb(Search& search) {
  while (true) {
    const double good_enough = search.current_cost() - search.MinGain();
    std::optional<RelationTopology> best;
    double best_cost = kInfinity;
    for (RelationTopology& neighbour : search.Neighbours()) {
      const std::optional<double> cost = search.Cost(neighbour, std::min(best_cost, good_enough));
      if (search.stopped()) return search.Finish("");
      if (cost && *cost < best_cost) {
        best = std::move(neighbour);
        best_cost = *cost;
      }
    }
    if (!best || best_cost >= good_enough) {
      std::vector<RelationTopology> all = search.AllNeighbours();
      std::shuffle(all.begin(), all.end(), search.rng());
      for (RelationTopology& neighbour : all) {
        const std::optional<double> cost = search.Cost(neighbour, good_enough);
        if (search.stopped()) return search.Finish("");
        if (cost && *cost < good_enough) {
          best = std::move(neighbour);
          best_cost = *cost;
          break;
        }
      }
    }
    if (!best || best_cost >= good_enough) return search.Finish("converged");
    search.Move(std::move(*best), best_cost);
  }
}

// Takes the first sampled neighbour within a shrinking tolerance of the
// current cost; the comparison is with the current cost, as the original
// code does (its launch file's comment speaks of the best cost).
OptimizationResult RecordHunt(Search& search, const OptimizerOptions& options) {
  double delta = options.initial_cost_delta;
  while (true) {
    bool moved = false;
    for (bool exhaustive : {false, true}) {
      for (RelationTopology& neighbour :
           exhaustive ? search.AllNeighbours() : search.Neighbours()) {
        const double acceptable =
            std::isinf(search.current_cost()) ? kInfinity : (1.0 + delta) * search.current_cost();
        const std::optional<double> cost = search.Cost(neighbour, acceptable);
        if (search.stopped()) return search.Finish("");
        if (!cost || std::isinf(*cost)) continue;
        if (std::isinf(search.current_cost()) || *cost < (1.0 + delta) * search.current_cost()) {
          delta = std::max(0.0, delta - options.initial_cost_delta * options.cost_delta_decrease);
          search.Move(std::move(neighbour), *cost);
          moved = true;
          break;
        }
      }
      if (moved) break;
    }
    if (!moved) return search.Finish("converged");
  }
}

// Accepts a worse neighbour with probability exp(-increase / T); T cools
// geometrically with the neighbours visited. Returns the best topology seen.
OptimizationResult Anneal(Search& search, const OptimizerOptions& options) {
  double temperature = options.start_temperature;
  int visited = 0;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  while (temperature > options.end_temperature) {
    bool any = false;
    for (RelationTopology& neighbour : search.Neighbours()) {
      const std::optional<double> cost = search.Cost(neighbour);
      if (search.stopped()) return search.Finish("");
      if (!cost) continue;
      any = true;
      if (++visited % std::max(1, options.repetitions) == 0) temperature *= options.cooling_factor;
      const double old_cost = search.current_cost();
      bool accept = *cost < old_cost;
      if (!accept && !std::isinf(*cost)) {
        // 1 - U lies in (0, 1], so a zero probability never accepts.
        accept = std::isinf(old_cost) ||
                 std::exp(-(*cost - old_cost) / temperature) >= 1.0 - unit(search.rng());
      }
      if (accept) {
        search.Move(std::move(neighbour), *cost);
        break;
      }
      if (temperature <= options.end_temperature) break;
    }
    if (!any) return search.Finish("converged");
  }
  return search.Finish("cooled");
}

}  // namespace

OptimizationResult Optimize(TopologyObjective& objective, const RelationUniverse& universe,
                            const RelationTopology& start, const OptimizerOptions& options,
                            const OptimizerObserver& observer) {
  Search search(objective, universe, options, observer);
  if (!search.Begin(start)) return search.Finish("");
  switch (options.kind) {
    case OptimizerKind::kHillClimbing:
      return HillClimb(search);
    case OptimizerKind::kRecordHunt:
      return RecordHunt(search, options);
    case OptimizerKind::kSimulatedAnnealing:
      return Anneal(search, options);
  }
  return search.Finish("converged");
}

const char* ToString(OptimizerKind kind) {
  switch (kind) {
    case OptimizerKind::kHillClimbing:
      return "hill climbing";
    case OptimizerKind::kRecordHunt:
      return "record hunt";
    case OptimizerKind::kSimulatedAnnealing:
      return "simulated annealing";
  }
  return "unknown";
}

}  // namespace sightline::core
