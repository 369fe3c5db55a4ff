#include "core/topology_selection/topology_evaluator.h"

#include <time.h>

#include <atomic>

#include "core/ism_tree_builder.h"
#include "core/parallel_for.h"
#include "core/scene_recognizer.h"

namespace sightline::core {
namespace {

// CPU time of the calling thread: what one recognition costs, unaffected by
// the other evaluation threads sharing the machine.
double ThreadCpuMicroseconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e6 + static_cast<double>(now.tv_nsec) * 1e-3;
}

struct Outcome {
  bool accepted = false;
  long long work = 0;
  double us = 0.0;
};

}  // namespace

double TopologyEvaluation::FalsePositiveRate() const {
  return invalid_count > 0 ? static_cast<double>(false_positives) / invalid_count : -1.0;
}

double TopologyEvaluation::FalseNegativeRate() const {
  return false_negatives >= 0 && valid_count > 0
             ? static_cast<double>(false_negatives) / valid_count
             : -1.0;
}

TopologyEvaluator::TopologyEvaluator(std::string category, const Tracks& tracks,
                                     std::vector<ObjectSymmetry> symmetry,
                                     RecognitionParameters parameters, TestSet test_set,
                                     EvaluatorOptions options)
    : category_(std::move(category)),
      tracks_(tracks),
      symmetry_(std::move(symmetry)),
      parameters_(parameters),
      test_set_(std::move(test_set)),
      options_(options) {}

SceneModel TopologyEvaluator::Build(const RelationTopology& topology) const {
  return BuildIsmTree(category_, tracks_, symmetry_, topology, parameters_);
}

int TopologyEvaluator::evaluations() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(memo_.size());
}

TopologyEvaluation TopologyEvaluator::Evaluate(const RelationTopology& topology,
                                               int false_positive_limit) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = memo_.find(topology.relations()); it != memo_.end()) {
      // An abandoned evaluation answers a limit no higher than where it stopped.
      if (!it->second.abandoned || false_positive_limit <= it->second.false_positives)
        return it->second;
    }
  }
  TopologyEvaluation evaluation = Measure(topology, test_set_, /*count_false_negatives=*/false,
                                          /*check_height=*/true, false_positive_limit);
  std::lock_guard lock(mutex_);
  return memo_.insert_or_assign(topology.relations(), std::move(evaluation)).first->second;
}

TopologyEvaluation TopologyEvaluator::EvaluateOn(const RelationTopology& topology,
                                                 const TestSet& test_set) const {
  return Measure(topology, test_set, /*count_false_negatives=*/true, /*check_height=*/false);
}

TopologyEvaluation TopologyEvaluator::EvaluateUnbounded(const RelationTopology& topology) const {
  return Measure(topology, test_set_, /*count_false_negatives=*/false, /*check_height=*/false);
}

TopologyEvaluation TopologyEvaluator::Measure(const RelationTopology& topology,
                                              const TestSet& test_set, bool count_false_negatives,
                                              bool check_height, int false_positive_limit) const {
  TopologyEvaluation evaluation;
  evaluation.topology = topology;
  SceneModel model = Build(topology);
  evaluation.tree_height = model.TreeHeight();
  if (check_height && evaluation.tree_height > options_.max_tree_height) {
    evaluation.admissible = false;
    return evaluation;
  }
  const SceneRecognizer recognizer(std::move(model));
  std::vector<const TestConfiguration*> configurations;
  for (const auto& c : test_set.invalid) configurations.push_back(&c);
  const size_t invalid = configurations.size();
  // Without invalid configurations the valid ones still tell the cost apart.
  count_false_negatives = count_false_negatives || invalid == 0;
  if (count_false_negatives) {
    for (const auto& c : test_set.valid) configurations.push_back(&c);
  }
  std::vector<Outcome> outcomes(configurations.size());
  std::atomic<int> accepted_invalid{0};
  std::atomic<bool> abandoned{false};
  ParallelFor(static_cast<int>(configurations.size()), options_.threads, [&](int i) {
    if (abandoned.load(std::memory_order_relaxed)) return;
    Outcome& outcome = outcomes[i];
    const double start = ThreadCpuMicroseconds();
    outcome.accepted = Accepts(recognizer, configurations[i]->objects,
                               options_.confidence_threshold, outcome.work);
    outcome.us = ThreadCpuMicroseconds() - start;
    if (outcome.accepted && static_cast<size_t>(i) < invalid &&
        accepted_invalid.fetch_add(1) + 1 >= false_positive_limit) {
      abandoned = true;
    }
  });
  if (abandoned) {
    evaluation.abandoned = true;
    evaluation.false_positives = false_positive_limit;
    evaluation.invalid_count = static_cast<int>(invalid);
    return evaluation;
  }
  evaluation.invalid_count = static_cast<int>(invalid);
  if (count_false_negatives) {
    evaluation.valid_count = static_cast<int>(configurations.size() - invalid);
    evaluation.false_negatives = 0;
  }
  double work = 0.0;
  double us = 0.0;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (i < invalid) {
      evaluation.false_positives += outcomes[i].accepted ? 1 : 0;
    } else {
      evaluation.false_negatives += outcomes[i].accepted ? 0 : 1;
    }
    work += static_cast<double>(outcomes[i].work);
    us += outcomes[i].us;
  }
  if (!outcomes.empty()) {
    evaluation.mean_work = work / static_cast<double>(outcomes.size());
    evaluation.mean_recognition_us = us / static_cast<double>(outcomes.size());
  }
  return evaluation;
}

}  // namespace sightline::core
