#include "core/topology_selection/topology_selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "core/heuristic_trainer.h"
#include "core/topology_selection/constructive_start.h"
#include "core/topology_selection/pair_recognizers.h"

namespace sightline::core {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The evaluator's figures through the cost function; remembers the
// cheapest topology it was asked about, which may be a neighbour the
// search never moved to.
class EvaluatorObjective : public TopologyObjective {
 public:
  EvaluatorObjective(TopologyEvaluator& evaluator, const TopologyCost& cost)
      : evaluator_(evaluator), cost_(cost) {}

  std::optional<double> Cost(const RelationTopology& topology, double bound) override {
    const TopologyEvaluation evaluation =
        evaluator_.Evaluate(topology, cost_.FalsePositiveLimit(bound));
    if (!evaluation.admissible) return std::nullopt;
    if (evaluation.abandoned) return kInfinity;
    const double cost = cost_(evaluation);
    if (!best_ || cost < best_cost_) {
      best_ = evaluation;
      best_cost_ = cost;
    }
    return cost;
  }
  int Evaluations() const override { return evaluator_.evaluations(); }
  double MinGain(const RelationTopology& current) override {
    return cost_.EffortWorth(cost_.min_effort_gain() * evaluator_.Evaluate(current).mean_work);
  }

  const std::optional<TopologyEvaluation>& best() const { return best_; }
  double best_cost() const { return best_cost_; }

 private:
  TopologyEvaluator& evaluator_;
  const TopologyCost& cost_;
  std::optional<TopologyEvaluation> best_;
  double best_cost_ = kInfinity;
};

class Clock {
 public:
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

RelationUniverse CoOccurringPairs(const Tracks& tracks) {
  RelationUniverse universe;
  universe.object_count = static_cast<int>(tracks.objects.size());
  for (int a = 0; a < universe.object_count; ++a) {
    for (int b = a + 1; b < universe.object_count; ++b) {
      if (tracks.CoOccurrences(a, b) > 0) universe.relations.push_back({a, b});
    }
  }
  return universe;
}

SelectionResult SelectTopology(const std::string& category, const Tracks& tracks,
                               const std::vector<ObjectSymmetry>& symmetry,
                               const RecognitionParameters& parameters,
                               const SelectionOptions& options, const SelectionObserver& observer) {
  const Clock clock;
  const int n = static_cast<int>(tracks.objects.size());
  const int threads = options.evaluator.threads;
  SelectionResult result;
  SelectionProgress progress;
  const Interruption& interruption = options.interruption;
  bool cancelled = false;
  auto report = [&](const std::string& stage, double fraction) {
    progress.stage = stage;
    progress.fraction = fraction;
    if ((observer && !observer(progress)) || interruption.Stopped()) cancelled = true;
    return !cancelled && !interruption.Expired();
  };
  // Before a topology is chosen there is nothing to return.
  auto stop = [&](const std::string& stage) {
    if (cancelled || interruption.Stopped()) {
      result.termination = "cancelled";
    } else {
      result.termination = "time budget";
      result.unfinished_stage = stage;
    }
    return result;
  };

  if (!report("test set", 0.0)) return stop("test set");
  // Labelled as the complete topology would, pair by pair: its own tree
  // costs more with every object.
  const PairRecognizers pairs(tracks, symmetry, parameters, threads, interruption);
  if (!report("test set", 0.0)) return stop("test set");
  const double threshold = options.evaluator.confidence_threshold;
  const Labeller complete = [&](const std::vector<ObjectObservation>& objects) {
    return pairs.AcceptsAll(objects, threshold, interruption);
  };
  TestSetOptions search_set = options.test_set;
  search_set.seed = options.seed;
  search_set.confidence_threshold = threshold;
  EvaluatorOptions evaluator_options = options.evaluator;
  evaluator_options.interruption = interruption;
  TopologyEvaluator evaluator(
      category, tracks, symmetry, parameters,
      GenerateTestSet(tracks, complete, search_set, threads,
                      [&](double f) { return report("test set", 0.15 * std::min(1.0, f)); }),
      evaluator_options, pairs);
  if (!report("test set", 0.15)) return stop("test set");
  // Validation draws a set as large again; the search leaves it that time.
  const double test_set_s = clock.Elapsed();
  result.search_valid = static_cast<int>(evaluator.test_set().valid.size());
  result.search_invalid = static_cast<int>(evaluator.test_set().invalid.size());

  if (!report("bounds", 0.15)) return stop("bounds");
  std::vector<TopologyEvaluation> stars;
  for (int i = 0; i < n; ++i) {
    stars.push_back(evaluator.Evaluate(RelationTopology::Star(n, i)));
    if (!report("bounds", 0.15 + 0.15 * (i + 1) / (n + 1))) return stop("bounds");
  }
  const TopologyCost cost(stars, evaluator.EvaluateUnbounded(RelationTopology::Complete(n)),
                          options.weights);
  if (!report("bounds", 0.3)) return stop("bounds");
  EvaluatorObjective objective(evaluator, cost);

  const RelationUniverse universe = CoOccurringPairs(tracks);
  RelationTopology start = RelationTopology::Star(n, 0);
  double start_cost = kInfinity;
  for (const TopologyEvaluation& star : stars) {
    if (const double c = objective.Cost(star.topology, kInfinity).value_or(kInfinity);
        c < start_cost) {
      start = star.topology;
      start_cost = c;
    }
  }
  std::mt19937_64 rng(options.seed);
  if (options.start == StartTopology::kConstructive) {
    // The heuristic trainer's spanning tree costs one clustering pass and
    // one evaluation; where groups of objects move together it is already
    // near the optimum (synthetic scenes: no false positive with n - 1
    // relations), which the search would otherwise climb to for minutes.
    const RelationTopology heuristic = HeuristicTopology(tracks, {}, interruption);
    const bool in_universe = std::all_of(
        heuristic.relations().begin(), heuristic.relations().end(), [&](const Relation& r) {
          return std::find(universe.relations.begin(), universe.relations.end(), r) !=
                 universe.relations.end();
        });
    if (in_universe && heuristic.IsConnected()) {
      if (const double c = objective.Cost(heuristic, start_cost).value_or(kInfinity);
          c < start_cost) {
        start = heuristic;
        start_cost = c;
      }
    }
    // Along the sequence the cost falls with the false positives, then
    // rises with the effort: stop once it has risen a few steps running.
    constexpr int kRisesToStop = 3;
    int rises = 0;
    double previous = kInfinity;
    std::optional<RelationRejections> own;
    if (!evaluator.rejections()) {
      own.emplace(pairs, evaluator.test_set(), options.evaluator.confidence_threshold, threads,
                  interruption);
    }
    const RelationRejections& rejections = own ? *own : *evaluator.rejections();
    for (const ConstructiveStep& step : ConstructiveSequence(rejections, universe)) {
      // Past the deadline the cheapest start so far is searched from.
      if (!report("bounds", 0.3)) break;
      const double c = objective.Cost(step.topology, start_cost).value_or(kInfinity);
      if (c < start_cost) {
        start = step.topology;
        start_cost = c;
      }
      rises = c >= previous ? rises + 1 : 0;
      if (rises == kRisesToStop) break;
      previous = c;
    }
  } else if (options.start == StartTopology::kGiven && options.given_start) {
    start = *options.given_start;
  } else if (options.start == StartTopology::kRandom) {
    // A random start the search can leave: one of finite cost.
    for (int attempt = 0; attempt < 100; ++attempt) {
      RelationTopology candidate = RandomConnectedTopology(universe, rng);
      if (const auto c = objective.Cost(candidate, kInfinity); c && !std::isinf(*c)) {
        start = std::move(candidate);
        break;
      }
    }
  }

  OptimizerOptions search = options.optimizer;
  search.seed = options.seed;
  const double before_search = clock.Elapsed();
  if (search.time_budget_s > 0) {
    search.time_budget_s = std::max(1e-3, search.time_budget_s - before_search - test_set_s);
  }
  auto budget_fraction = [&](const OptimizerStep& step) {
    double f = 0.0;
    if (search.time_budget_s > 0) f = std::max(f, step.elapsed_s / search.time_budget_s);
    if (search.max_evaluations > 0)
      f = std::max(f, static_cast<double>(step.evaluations) / search.max_evaluations);
    return std::min(1.0, f);
  };
  auto on_step = [&](const OptimizerStep& step) {
    progress.iteration = step.iteration;
    progress.evaluations = step.evaluations;
    progress.best_cost = objective.best_cost();
    if (objective.best()) {
      progress.best_false_positive_rate = objective.best()->FalsePositiveRate();
      progress.best_mean_recognition_us = objective.best()->mean_recognition_us;
    }
    return report("search", 0.3 + 0.6 * budget_fraction(step));
  };
  if (cancelled || interruption.Stopped()) return stop("bounds");
  if (interruption.Expired() && !objective.best()) return stop("bounds");
  result.search = Optimize(objective, universe, start, search, on_step);
  result.search_s = clock.Elapsed() - before_search;
  if (cancelled || interruption.Stopped()) return stop("search");

  result.topology = objective.best() ? objective.best()->topology : start;
  result.cost = objective.best_cost();
  result.on_search_set = evaluator.Evaluate(result.topology);
  result.termination = interruption.Expired() ? "time budget" : result.search.termination;

  // Past the deadline the choice stands, unmeasured on a fresh set.
  if (!report("validation", 0.9)) return cancelled ? stop("validation") : result;
  TestSetOptions fresh_set = search_set;
  fresh_set.seed = options.seed + 1;
  const TestSet fresh = GenerateTestSet(tracks, complete, fresh_set, threads, [&](double f) {
    return report("validation", 0.9 + 0.09 * std::min(1.0, f));
  });
  if (cancelled) return stop("validation");
  if (interruption.Expired()) {
    result.termination = "time budget";
    return result;
  }
  const TopologyEvaluation measured = evaluator.EvaluateOn(result.topology, fresh);
  if (cancelled || interruption.Stopped()) return stop("validation");
  if (!interruption.Expired()) result.on_fresh_set = measured;
  if (!report("validation", 1.0) && cancelled) return stop("validation");
  return result;
}

}  // namespace sightline::core
