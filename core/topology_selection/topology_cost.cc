#include "core/topology_selection/topology_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sightline::core {

TopologyCost::TopologyCost(const std::vector<TopologyEvaluation>& stars,
                           const TopologyEvaluation& complete, CostWeights weights)
    : weights_(weights), min_work_(complete.mean_work), max_work_(complete.mean_work) {
  const int invalid = stars.empty() ? complete.invalid_count : stars.front().invalid_count;
  allowed_false_positives_ = static_cast<int>(
      std::floor(weights_.max_false_positive_rate * static_cast<double>(invalid) + 1e-9));
  for (const TopologyEvaluation& star : stars) {
    if (!star.admissible) continue;
    max_false_positives_ = std::max(max_false_positives_, star.false_positives);
    min_work_ = std::min(min_work_, star.mean_work);
  }
  // The effort measure is deterministic, so the original's 5 % timing-noise
  // margin on the upper bound is not needed.
}

int TopologyCost::FalsePositiveLimit(double bound) const {
  constexpr int kNone = std::numeric_limits<int>::max();
  if (!std::isfinite(bound) || max_false_positives_ == 0 || weights_.false_positives <= 0)
    return kNone;
  // The least the effort term can be: no work at all.
  const double least_runtime = EffortWorth(-min_work_);
  const double share = (bound - least_runtime) / weights_.false_positives;
  const double count = std::ceil(share * max_false_positives_ - 1e-9);
  // More than the worst star's count costs infinity anyway.
  int limit =
      static_cast<int>(std::clamp(count, 0.0, static_cast<double>(max_false_positives_ + 1)));
  if (bound <= kBeyondRate + least_runtime) limit = std::min(limit, allowed_false_positives_ + 1);
  return limit;
}

double TopologyCost::EffortWorth(double work) const {
  return max_work_ > min_work_ ? weights_.runtime * work / (max_work_ - min_work_) : 0.0;
}

double TopologyCost::operator()(const TopologyEvaluation& evaluation) const {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!evaluation.admissible) return kInfinity;
  if (evaluation.false_positives > max_false_positives_) return kInfinity;
  if (evaluation.mean_work > max_work_) return kInfinity;
  const double fp = max_false_positives_ > 0
                        ? static_cast<double>(evaluation.false_positives) / max_false_positives_
                        : 0.0;
  const double fn = std::max(0.0, evaluation.FalseNegativeRate());
  const double beyond = evaluation.false_positives > allowed_false_positives_ ? kBeyondRate : 0.0;
  return beyond + weights_.false_positives * fp + weights_.false_negatives * fn +
         EffortWorth(evaluation.mean_work - min_work_);
}

}  // namespace sightline::core
