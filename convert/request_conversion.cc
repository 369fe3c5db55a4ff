#include "convert/request_conversion.h"

#include "convert/proto_conversion.h"

namespace sightline::convert {

core::LearnOptions ToLearnOptions(const v1::LearnRequest& request, core::SymmetryTable symmetries,
                                  int threads) {
  core::LearnOptions options;
  switch (request.strategy()) {
    case v1::TOPOLOGY_STRATEGY_STAR:
      options.strategy = core::TopologyStrategy::kStar;
      break;
    case v1::TOPOLOGY_STRATEGY_COMPLETE:
      options.strategy = core::TopologyStrategy::kComplete;
      break;
    case v1::TOPOLOGY_STRATEGY_EXPLICIT:
      options.strategy = core::TopologyStrategy::kExplicit;
      break;
    case v1::TOPOLOGY_STRATEGY_HEURISTIC:
      options.strategy = core::TopologyStrategy::kHeuristic;
      break;
    default:
      options.strategy = core::TopologyStrategy::kOptimized;
      break;
  }
  // Unset (zero) selection options keep the library's defaults.
  core::SelectionOptions& selection = options.selection;
  switch (request.optimizer()) {
    case v1::OPTIMIZER_HILL_CLIMBING:
      selection.optimizer.kind = core::OptimizerKind::kHillClimbing;
      break;
    case v1::OPTIMIZER_SIMULATED_ANNEALING:
      selection.optimizer.kind = core::OptimizerKind::kSimulatedAnnealing;
      break;
    case v1::OPTIMIZER_RECORD_HUNT:
      selection.optimizer.kind = core::OptimizerKind::kRecordHunt;
      break;
    default:
      break;
  }
  if (request.seed() != 0) selection.seed = request.seed();
  if (request.time_budget_s() > 0) selection.optimizer.time_budget_s = request.time_budget_s();
  if (request.max_evaluations() > 0)
    selection.optimizer.max_evaluations = request.max_evaluations();
  if (request.false_positive_weight() > 0)
    selection.weights.false_positives = request.false_positive_weight();
  if (request.false_negative_weight() > 0)
    selection.weights.false_negatives = request.false_negative_weight();
  if (request.runtime_weight() > 0) selection.weights.runtime = request.runtime_weight();
  selection.evaluator.threads = threads;
  for (const auto& relation : request.relations()) {
    options.relations.push_back(
        {{relation.a().type(), relation.a().id()}, {relation.b().type(), relation.b().id()}});
  }
  if (request.has_star_center()) {
    options.star_center = core::ObjectKey{request.star_center().type(), request.star_center().id()};
  }
  MergeSymmetries(request.object_types(), symmetries);
  options.symmetries = std::move(symmetries);
  options.parameters = ToCore(request.parameters());
  return options;
}

core::RecognitionParameters WithOverrides(core::RecognitionParameters parameters,
                                          const v1::RecognitionParameters& overrides) {
  if (overrides.bin_size() > 0) parameters.bin_size = overrides.bin_size();
  if (overrides.max_angle_deg() > 0) parameters.max_angle_deg = overrides.max_angle_deg();
  const v1::DetectorNoise& noise = overrides.detector_noise();
  if (noise.has_position_m()) parameters.detector_noise.position_m = noise.position_m();
  if (noise.has_angle_deg()) parameters.detector_noise.angle_deg = noise.angle_deg();
  return parameters;
}

}  // namespace sightline::convert
