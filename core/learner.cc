#include "core/learner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/ism_tree_builder.h"
#include "core/learning_bounds.h"
#include "core/tracks.h"

namespace sightline::core {
namespace {

LearnResult Fail(LearnSummary summary, LearnError::Reason reason, std::string field,
                 std::string message) {
  summary.termination = "failed: " + message;
  return {LearnError{reason, std::move(field), std::move(message)}, std::move(summary)};
}

LearnResult Cancelled(LearnSummary summary) {
  summary.termination = "cancelled";
  return {LearnError{LearnError::Reason::kCancelled, "", "learning was cancelled"},
          std::move(summary)};
}

std::string Size(const Tracks& tracks) {
  return std::to_string(tracks.objects.size()) + " objects in " +
         std::to_string(tracks.snapshot_count) + " snapshots";
}

std::string Describe(const ObjectKey& key) {
  return key.id.empty() ? key.type : key.type + "#" + key.id;
}

}  // namespace

const char* ToString(TopologyStrategy strategy) {
  switch (strategy) {
    case TopologyStrategy::kStar:
      return "star";
    case TopologyStrategy::kComplete:
      return "complete";
    case TopologyStrategy::kExplicit:
      return "explicit";
    case TopologyStrategy::kHeuristic:
      return "heuristic";
    case TopologyStrategy::kOptimized:
      return "optimized";
  }
  return "unknown";
}

std::string LearnSummary::BriefReport() const {
  std::ostringstream out;
  out << ToString(strategy) << " topology";
  if (optimizer) out << " (" << ToString(*optimizer) << ")";
  out << ": " << relation_count << " relations over " << object_count << " objects, " << ism_count
      << " ISMs (height " << tree_height << "), " << stored_relation_poses
      << " relation poses from " << snapshot_count << " snapshots";
  if (selection_snapshot_count > 0 && selection_snapshot_count < snapshot_count)
    out << " (the topology selected on " << selection_snapshot_count << " of them)";
  if (false_positive_rate >= 0) {
    out << "; on " << test_invalid << " invalid / " << test_valid
        << " valid test configurations: false positives " << 100.0 * false_positive_rate
        << " %, false negatives " << 100.0 * std::max(0.0, false_negative_rate) << " %, "
        << mean_recognition_us << " us per recognition; " << evaluations << " topologies evaluated";
  }
  out << "; " << duration_s << " s";
  if (search_s > 0) out << " (search " << search_s << " s)";
  out << ", " << termination;
  return out.str();
}

std::vector<ObjectSymmetry> TrackSymmetries(const Tracks& tracks, const SymmetryTable& table) {
  std::vector<ObjectSymmetry> symmetry(tracks.objects.size());
  for (size_t i = 0; i < tracks.objects.size(); ++i) {
    if (auto it = table.find(tracks.objects[i].type); it != table.end()) symmetry[i] = it->second;
  }
  return symmetry;
}

LearnResult Learn(const std::string& category, const std::vector<Snapshot>& snapshots,
                  const LearnOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  LearnSummary summary;
  summary.strategy = options.strategy;

  const Tracks tracks = MakeTracks(snapshots);
  summary.snapshot_count = tracks.snapshot_count;
  summary.object_count = static_cast<int>(tracks.objects.size());
  if (tracks.snapshot_count < options.min_snapshots) {
    return Fail(summary, LearnError::Reason::kUnlearnable, "snapshots",
                "category '" + category + "' has " + std::to_string(tracks.snapshot_count) +
                    " non-empty snapshot(s); at least " + std::to_string(options.min_snapshots) +
                    " are needed to learn how the scene varies");
  }
  if (tracks.objects.size() < 2) {
    return Fail(summary, LearnError::Reason::kUnlearnable, "snapshots",
                "category '" + category + "' has " + std::to_string(tracks.objects.size()) +
                    " object(s); a scene needs at least 2 to have a relation");
  }
  const int n = static_cast<int>(tracks.objects.size());

  const std::vector<ObjectSymmetry> symmetry = TrackSymmetries(tracks, options.symmetries);
  // The selection's budget bounds every strategy's search for a topology.
  const double budget_s = options.selection.optimizer.time_budget_s;
  const Interruption interruption(
      options.stop, budget_s > 0
                        ? start + std::chrono::duration_cast<Interruption::Clock::duration>(
                                      std::chrono::duration<double>(budget_s))
                        : Interruption::Clock::time_point::max());
  const bool optimized = options.strategy == TopologyStrategy::kOptimized;
  const Tracks judged = optimized ? Thinned(tracks, options.selection.max_snapshots) : Tracks{};
  if (options.max_memory_bytes > 0) {
    const LearningFootprint footprint = EstimateLearning(tracks, judged, options);
    if (footprint.bytes > options.max_memory_bytes) {
      return Fail(summary, LearnError::Reason::kOverLimit, "snapshots",
                  "learning category '" + category + "' (" + Size(tracks) + ") with the " +
                      ToString(options.strategy) + " topology would hold about " +
                      FormatBytes(footprint.bytes) + " in its " + footprint.stage +
                      ", over the learning memory limit of " +
                      FormatBytes(options.max_memory_bytes) + "; learn it " +
                      (footprint.stage == "topology selection" ||
                               options.strategy == TopologyStrategy::kComplete
                           ? "with strategy star or heuristic, or "
                           : "") +
                      "from fewer objects or snapshots");
    }
  }
  auto out_of_time = [&](const std::string& stage) {
    return Fail(summary, LearnError::Reason::kOutOfTime, "time_budget_s",
                "the time budget of " + std::to_string(static_cast<int>(std::ceil(budget_s))) +
                    " s ran out in the " + stage + " stage, before a topology was chosen, for '" +
                    category + "' (" + Size(tracks) +
                    "); raise time_budget_s, or learn it with strategy star or heuristic");
  };

  RelationTopology topology;
  std::string termination = "converged";
  switch (options.strategy) {
    case TopologyStrategy::kStar: {
      int center = ChooseReferenceObject(tracks);
      if (options.star_center) {
        center = tracks.Find(options.star_center->type, options.star_center->id);
        if (center < 0) {
          return Fail(summary, LearnError::Reason::kInvalid, "star_center",
                      "object " + Describe(*options.star_center) + " is not in category '" +
                          category + "'");
        }
      }
      topology = RelationTopology::Star(n, center);
      break;
    }
    case TopologyStrategy::kComplete:
      topology = RelationTopology::Complete(n);
      break;
    case TopologyStrategy::kExplicit: {
      std::vector<Relation> relations;
      for (size_t i = 0; i < options.relations.size(); ++i) {
        const auto& [a_key, b_key] = options.relations[i];
        const int a = tracks.Find(a_key.type, a_key.id);
        const int b = tracks.Find(b_key.type, b_key.id);
        const std::string field = "relations[" + std::to_string(i) + "]";
        if (a < 0)
          return Fail(summary, LearnError::Reason::kInvalid, field + ".a",
                      "object " + Describe(a_key) + " is not in category '" + category + "'");
        if (b < 0)
          return Fail(summary, LearnError::Reason::kInvalid, field + ".b",
                      "object " + Describe(b_key) + " is not in category '" + category + "'");
        if (a == b)
          return Fail(summary, LearnError::Reason::kInvalid, field,
                      "relates " + Describe(a_key) + " to itself");
        if (tracks.CoOccurrences(a, b) == 0) {
          return Fail(summary, LearnError::Reason::kInvalid, field,
                      Describe(a_key) + " and " + Describe(b_key) + " are never seen together");
        }
        relations.push_back({a, b});
      }
      topology = RelationTopology(n, std::move(relations));
      if (!topology.IsConnected()) {
        return Fail(summary, LearnError::Reason::kInvalid, "relations",
                    "the relations do not connect all " + std::to_string(n) +
                        " objects of category '" + category + "'");
      }
      break;
    }
    case TopologyStrategy::kHeuristic:
      topology = HeuristicTopology(tracks, options.heuristic, interruption);
      if (interruption.Stopped()) return Cancelled(summary);
      if (interruption.Expired()) return out_of_time("heuristic clustering");
      break;
    case TopologyStrategy::kOptimized: {
      summary.selection_snapshot_count = judged.snapshot_count;
      SelectionOptions selection = options.selection;
      selection.interruption = interruption;
      const SelectionResult selected = SelectTopology(
          category, judged, symmetry, options.parameters, selection, options.observer);
      if (selected.termination == "cancelled") return Cancelled(summary);
      if (!selected.unfinished_stage.empty()) return out_of_time(selected.unfinished_stage);
      topology = selected.topology;
      termination = selected.termination;
      summary.optimizer = options.selection.optimizer.kind;
      summary.false_positive_rate = selected.on_fresh_set.FalsePositiveRate();
      summary.false_negative_rate = selected.on_fresh_set.FalseNegativeRate();
      summary.mean_recognition_us = selected.on_fresh_set.mean_recognition_us;
      summary.test_valid = selected.on_fresh_set.valid_count;
      summary.test_invalid = selected.on_fresh_set.invalid_count;
      summary.evaluations = selected.search.evaluations;
      summary.iterations = selected.search.iterations;
      summary.search_s = selected.search_s;
      break;
    }
  }

  if (options.stop.stop_requested()) return Cancelled(summary);
  SceneModel model = BuildIsmTree(category, tracks, symmetry, topology, options.parameters);
  summary.relation_count = static_cast<int>(topology.relations().size());
  summary.ism_count = static_cast<int>(model.isms.size());
  summary.tree_height = model.TreeHeight();
  summary.stored_relation_poses = model.StoredRelationCount();
  summary.termination = termination;
  summary.duration_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {std::move(model), std::move(summary)};
}

}  // namespace sightline::core
