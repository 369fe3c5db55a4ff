#pragma once
// Learning a scene category model from demonstrations: Options in, Summary out.

#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/scene_object.h"

namespace sightline::core {

enum class TopologyStrategy {
  kStar,      // one ISM around the most often seen, least moving object (ism.md §3.1)
  kComplete,  // every pair of objects related: strictest, slowest
  kExplicit,  // LearnOptions::relations
};

struct ObjectKey {
  std::string type;
  std::string id;
  friend bool operator==(const ObjectKey&, const ObjectKey&) = default;
};

struct LearnOptions {
  TopologyStrategy strategy = TopologyStrategy::kComplete;
  // kExplicit: the related pairs; every object must occur in one.
  std::vector<std::pair<ObjectKey, ObjectKey>> relations;
  // kStar: the centre; default chosen by ChooseReferenceObject.
  std::optional<ObjectKey> star_center;
  // Symmetry per type; unlisted types are not symmetric.
  SymmetryTable symmetries;
  RecognitionParameters parameters;
  // Fewer snapshots than this cannot show how a scene varies.
  int min_snapshots = 2;
};

struct LearnSummary {
  TopologyStrategy strategy = TopologyStrategy::kComplete;
  int snapshot_count = 0;
  int object_count = 0;
  int relation_count = 0;
  int ism_count = 0;
  int tree_height = 0;
  long long stored_relation_poses = 0;
  double duration_s = 0.0;
  std::string termination;  // "converged" or why learning stopped

  std::string BriefReport() const;
};

struct LearnError {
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

}  // namespace sightline::core
