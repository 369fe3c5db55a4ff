#pragma once
// Relation topology selection (ism.md §8): generate test configurations,
// bound the cost by the star and complete topologies, search from a start
// topology, and judge the choice on a second, fresh test set.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/interruption.h"
#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/topology_selection/optimizer.h"
#include "core/topology_selection/test_set.h"
#include "core/topology_selection/topology_cost.h"
#include "core/topology_selection/topology_evaluator.h"
#include "core/tracks.h"

namespace sightline::core {

// kConstructive: the cheapest of the stars and of the constructive
// sequence (constructive_start.h); kBestStar: the cheapest star.
enum class StartTopology { kConstructive, kBestStar, kRandom, kGiven };

// The budget a learning job gets unless told otherwise: on two cores it
// lets a ten-object scene converge and bounds a slow one's wait.
inline OptimizerOptions DefaultSelectionSearch() {
  OptimizerOptions search;
  search.time_budget_s = 55.0;
  search.max_evaluations = 10000;
  return search;
}

struct SelectionOptions {
  uint64_t seed = 1;        // the search's test set uses it, the fresh one seed + 1
  TestSetOptions test_set;  // its seed is replaced by the above
  EvaluatorOptions evaluator;
  CostWeights weights;
  // Its seed is replaced. Its time budget covers the whole selection: the
  // search gets what the test set and the bounds left, minus as much again
  // for validation; those steps themselves are not cut short.
  OptimizerOptions optimizer = DefaultSelectionSearch();
  StartTopology start = StartTopology::kConstructive;
  std::optional<RelationTopology> given_start;
  // Learn selects on at most this many snapshots (Thinned, core/tracks.h)
  // and builds the model from all: a continuous recording repeats each
  // arrangement for many frames, and the selection's cost and memory grow
  // with every frame it judges. <= 0: all.
  int max_snapshots = 500;
  // Asked in every loop of every stage: a stop ends the selection
  // ("cancelled"); a passed deadline ends the search with the best so far,
  // validation unmeasured, and before the search leaves no topology.
  Interruption interruption = {};  // "= {}" keeps GCC quiet on designated initializers
};

struct SelectionProgress {
  std::string stage;  // "test set", "bounds", "search", "validation"
  double fraction = 0.0;
  int iteration = 0;
  int evaluations = 0;
  double best_cost = 0.0;
  double best_false_positive_rate = -1.0;  // on the search's test set
  double best_mean_recognition_us = 0.0;
};

// Returning false stops the selection at once ("cancelled").
using SelectionObserver = std::function<bool(const SelectionProgress&)>;

struct SelectionResult {
  RelationTopology topology;  // the cheapest topology evaluated
  double cost = 0.0;
  OptimizationResult search;
  TopologyEvaluation on_search_set;
  TopologyEvaluation on_fresh_set;  // false positives and negatives, time
  int search_valid = 0;
  int search_invalid = 0;
  double search_s = 0.0;    // wall time of the search stage alone
  std::string termination;  // the search's, "cancelled", or "time budget"
  // The stage the deadline ended before a topology was chosen; empty
  // otherwise. `topology` is then unset.
  std::string unfinished_stage;
};

SelectionResult SelectTopology(const std::string& category, const Tracks& tracks,
                               const std::vector<ObjectSymmetry>& symmetry,
                               const RecognitionParameters& parameters,
                               const SelectionOptions& options,
                               const SelectionObserver& observer = {});

// Pairs of objects seen together at least once.
RelationUniverse CoOccurringPairs(const Tracks& tracks);

}  // namespace sightline::core
