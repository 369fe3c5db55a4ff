#pragma once
// Learning a scene category model from demonstrations: Options in, Summary out.

#include <optional>
#include <stop_token>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/heuristic_trainer.h"
#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/scene_object.h"
#include "core/topology_selection/topology_selection.h"
#include "core/tracks.h"

namespace sightline::core {

enum class TopologyStrategy {
  kStar,       // one ISM around the most often seen, least moving object (ism.md §3.1)
  kComplete,   // every pair of objects related: strictest, slowest
  kExplicit,   // LearnOptions::relations
  kHeuristic,  // agglomerative clustering on stable relative directions (ism.md §7)
  kOptimized,  // relation topology selection (ism.md §8)
};

struct ObjectKey {
  std::string type;
  std::string id;
  friend bool operator==(const ObjectKey&, const ObjectKey&) = default;
};

struct LearnOptions {
  TopologyStrategy strategy = TopologyStrategy::kOptimized;
  // kExplicit: the related pairs; every object must occur in one.
  std::vector<std::pair<ObjectKey, ObjectKey>> relations;
  // kStar: the centre; default chosen by ChooseReferenceObject.
  std::optional<ObjectKey> star_center;
  // Symmetry per type; unlisted types are not symmetric.
  SymmetryTable symmetries;
  RecognitionParameters parameters;
  // Fewer snapshots than this cannot show how a scene varies.
  int min_snapshots = 2;
  HeuristicOptions heuristic;
  SelectionOptions selection;
  // kOptimized reports its progress here; returning false cancels learning.
  SelectionObserver observer;
  // Learning stops as soon as this is requested ("cancelled"), in whatever
  // stage: a cancelled job, a server shutting down.
  std::stop_token stop = {};
  // Refused up front when its estimated peak (learning_bounds.h) is
  // larger; <= 0: no limit.
  double max_memory_bytes = 0.0;
};

struct LearnSummary {
  TopologyStrategy strategy = TopologyStrategy::kOptimized;
  int snapshot_count = 0;
  int object_count = 0;
  int relation_count = 0;
  int ism_count = 0;
  int tree_height = 0;
  long long stored_relation_poses = 0;
  // Topology selection only (kOptimized): measured on a fresh test set the
  // search did not see; -1 when not measured.
  std::optional<OptimizerKind> optimizer;
  int selection_snapshot_count = 0;  // of snapshot_count, judged by the selection
  double false_positive_rate = -1.0;
  double false_negative_rate = -1.0;
  double mean_recognition_us = -1.0;
  int test_valid = 0;  // configurations of the fresh test set
  int test_invalid = 0;
  int evaluations = 0;  // distinct topologies evaluated
  int iterations = 0;   // moves of the search
  double duration_s = 0.0;
  // Of duration_s, the topology search's own wall time (topology selection
  // only; 0 otherwise): with "converged", how long it took to converge.
  double search_s = 0.0;
  // "converged", or why learning stopped: "time budget", "evaluation
  // budget", "cooled" (annealing), "cancelled".
  std::string termination;

  std::string BriefReport() const;
};

struct LearnError {
  enum class Reason {
    kInvalid,      // the request is wrong: a relation, a centre
    kUnlearnable,  // the category cannot be learned as it is: too few snapshots or objects
    kOverLimit,    // it would not fit max_memory_bytes
    kOutOfTime,    // the time budget ran out before a topology was chosen
    kCancelled,    // LearnOptions::stop or the observer said so
  };
  Reason reason = Reason::kInvalid;
  std::string field;  // the input at fault, e.g. "relations[2].b"
  std::string message;
};

struct LearnResult {
  std::variant<SceneModel, LearnError> outcome;
  LearnSummary summary;

  bool ok() const { return std::holds_alternative<SceneModel>(outcome); }
  const SceneModel& model() const { return std::get<SceneModel>(outcome); }
  SceneModel& model() { return std::get<SceneModel>(outcome); }
  const LearnError& error() const { return std::get<LearnError>(outcome); }
};

// Learns one ISM tree from all snapshots of the category's demonstrations.
LearnResult Learn(const std::string& category, const std::vector<Snapshot>& snapshots,
                  const LearnOptions& options);

const char* ToString(TopologyStrategy strategy);

// The symmetry of each track's type (none for types the table lacks).
std::vector<ObjectSymmetry> TrackSymmetries(const Tracks& tracks, const SymmetryTable& table);

}  // namespace sightline::core
