#include "core/topology_selection/topology_evaluator.h"

#include <time.h>

#include <algorithm>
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
    : TopologyEvaluator(
          std::move(category), tracks, symmetry, parameters, std::move(test_set), options,
          options.work_sample > 0
              ? PairRecognizers(tracks, symmetry, parameters, options.threads, options.interruption)
              : PairRecognizers(Tracks{}, {}, parameters, 1)) {}

TopologyEvaluator::TopologyEvaluator(std::string category, const Tracks& tracks,
                                     std::vector<ObjectSymmetry> symmetry,
                                     RecognitionParameters parameters, TestSet test_set,
                                     EvaluatorOptions options, const PairRecognizers& pairs)
    : category_(std::move(category)),
      tracks_(tracks),
      symmetry_(std::move(symmetry)),
      parameters_(parameters),
      test_set_(std::move(test_set)),
      options_(options) {
  if (options_.work_sample > 0) {
    rejections_.emplace(pairs, test_set_, options_.confidence_threshold, options_.threads,
                        options_.interruption);
    scattered_ = ScatteredConfigurations(test_set_, options_.scattered_sample, /*seed=*/1);
  }
}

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
  TopologyEvaluation evaluation =
      rejections_ ? Predict(topology, /*check_height=*/true, false_positive_limit)
                  : Measure(topology, test_set_, /*check_height=*/true, false_positive_limit);
  if (options_.interruption.Interrupted()) return evaluation;  // maybe cut short: not kept
  std::lock_guard lock(mutex_);
  return memo_.insert_or_assign(topology.relations(), std::move(evaluation)).first->second;
}

TopologyEvaluation TopologyEvaluator::EvaluateOn(const RelationTopology& topology,
                                                 const TestSet& test_set) const {
  return Measure(topology, test_set, /*check_height=*/false);
}

TopologyEvaluation TopologyEvaluator::EvaluateUnbounded(const RelationTopology& topology) const {
  return rejections_ ? Predict(topology, /*check_height=*/false)
                     : Measure(topology, test_set_, /*check_height=*/false);
}

TopologyEvaluation TopologyEvaluator::Predict(const RelationTopology& topology, bool check_height,
                                              int false_positive_limit) const {
  TopologyEvaluation evaluation;
  evaluation.topology = topology;
  evaluation.invalid_count = static_cast<int>(test_set_.invalid.size());
  evaluation.valid_count = static_cast<int>(test_set_.valid.size());
  // Counting comes first: most candidates are dropped before their tree is
  // built.
  const int false_positives = rejections_->FalsePositives(topology);
  if (false_positives >= false_positive_limit) {
    evaluation.abandoned = true;
    evaluation.false_positives = false_positive_limit;
    return evaluation;
  }
  SceneModel model = Build(topology);
  evaluation.tree_height = model.TreeHeight();
  if (check_height && evaluation.tree_height > options_.max_tree_height) {
    evaluation.admissible = false;
    return evaluation;
  }
  evaluation.false_positives = false_positives;
  evaluation.false_negatives = rejections_->FalseNegatives(topology);
  // The effort on configurations spread evenly over the set, the same ones
  // for every topology.
  std::vector<const TestConfiguration*> sample;
  const int total = evaluation.invalid_count + evaluation.valid_count;
  const int stride = std::max(1, (total + options_.work_sample - 1) / options_.work_sample);
  for (int i = 0; i < total; i += stride) {
    sample.push_back(i < evaluation.invalid_count ? &test_set_.invalid[i]
                                                  : &test_set_.valid[i - evaluation.invalid_count]);
  }
  for (const TestConfiguration& configuration : scattered_) sample.push_back(&configuration);
  const SceneRecognizer recognizer(std::move(model), /*judging=*/true);
  std::vector<Outcome> outcomes(sample.size());
  ParallelFor(static_cast<int>(sample.size()), options_.threads, [&](int i) {
    if (options_.interruption.Interrupted()) return;
    const double start = ThreadCpuMicroseconds();
    outcomes[i].accepted =
        Accepts(recognizer, sample[i]->objects, options_.confidence_threshold, outcomes[i].work);
    outcomes[i].us = ThreadCpuMicroseconds() - start;
  });
  if (options_.interruption.Interrupted()) {
    evaluation.abandoned = true;
    evaluation.false_positives = false_positive_limit;
    return evaluation;
  }
  double work = 0.0;
  double us = 0.0;
  for (const Outcome& outcome : outcomes) {
    work += static_cast<double>(outcome.work);
    us += outcome.us;
  }
  if (!outcomes.empty()) {
    evaluation.mean_work = work / static_cast<double>(outcomes.size());
    evaluation.mean_recognition_us = us / static_cast<double>(outcomes.size());
  }
  return evaluation;
}

TopologyEvaluation TopologyEvaluator::Measure(const RelationTopology& topology,
                                              const TestSet& test_set, bool check_height,
                                              int false_positive_limit) const {
  TopologyEvaluation evaluation;
  evaluation.topology = topology;
  SceneModel model = Build(topology);
  evaluation.tree_height = model.TreeHeight();
  if (check_height && evaluation.tree_height > options_.max_tree_height) {
    evaluation.admissible = false;
    return evaluation;
  }
  const SceneRecognizer recognizer(std::move(model), /*judging=*/true);
  std::vector<const TestConfiguration*> configurations;
  for (const auto& c : test_set.invalid) configurations.push_back(&c);
  const size_t invalid = configurations.size();
  for (const auto& c : test_set.valid) configurations.push_back(&c);
  std::vector<Outcome> outcomes(configurations.size());
  std::atomic<int> accepted_invalid{0};
  std::atomic<bool> abandoned{false};
  ParallelFor(static_cast<int>(configurations.size()), options_.threads, [&](int i) {
    if (abandoned.load(std::memory_order_relaxed)) return;
    if (options_.interruption.Interrupted()) {
      abandoned = true;
      return;
    }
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
  evaluation.valid_count = static_cast<int>(configurations.size() - invalid);
  evaluation.false_negatives = 0;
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
