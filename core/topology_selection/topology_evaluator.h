#pragma once
// Judges a relation topology on a test set (ism.md §8.3): its ISM tree is
// built and every configuration recognized; accepting an invalid one is a
// false positive, rejecting a valid one a false negative. Results are memoized per topology, and
// the configurations of one evaluation are recognized in parallel.

#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/interruption.h"
#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/topology_selection/pair_recognizers.h"
#include "core/topology_selection/relation_rejections.h"
#include "core/topology_selection/test_set.h"
#include "core/tracks.h"

namespace sightline::core {

struct TopologyEvaluation {
  RelationTopology topology;
  int tree_height = 0;
  bool admissible = true;  // tree no higher than allowed; the rest is unset otherwise
  // Stopped once false_positives reached the limit it was given: it has at
  // least that many, and its effort figures are unset.
  bool abandoned = false;
  int false_positives = 0;
  int invalid_count = 0;
  int false_negatives = -1;  // -1: not counted (abandoned, inadmissible)
  int valid_count = 0;
  // Per recognized configuration: the deterministic work measure of
  // SceneRecognizer::Recognize, and measured thread CPU time.
  double mean_work = 0.0;
  double mean_recognition_us = 0.0;

  double FalsePositiveRate() const;  // -1 without invalid configurations
  double FalseNegativeRate() const;  // -1 when not counted or without valid ones
};

struct EvaluatorOptions {
  double confidence_threshold = 0.99;
  int max_tree_height = 3;  // a single star has height 1
  int threads = 1;
  // On its own test set the evaluator counts false positives and negatives
  // from what each relation rejects alone (relation_rejections.h) and
  // recognizes only this many configurations, spread over the set, for the
  // effort; 0: recognizes every configuration and counts from that.
  int work_sample = 32;
  // Added to that sample: arrangements of the scene's objects that are not
  // the scene (ScatteredConfigurations), for what the model costs on other
  // scenes' queries. Only with work_sample > 0.
  int scattered_sample = 16;
  // Once interrupted, evaluations recognize nothing more and come back
  // abandoned, and the rejections stay incomplete: the caller checks it
  // and discards them.
  Interruption interruption = {};  // "= {}" keeps GCC quiet on designated initializers
};

class TopologyEvaluator {
 public:
  TopologyEvaluator(std::string category, const Tracks& tracks,
                    std::vector<ObjectSymmetry> symmetry, RecognitionParameters parameters,
                    TestSet test_set, EvaluatorOptions options);
  // The same, with the rejections counted by `pairs` (of the same tracks),
  // which the caller has built already.
  TopologyEvaluator(std::string category, const Tracks& tracks,
                    std::vector<ObjectSymmetry> symmetry, RecognitionParameters parameters,
                    TestSet test_set, EvaluatorOptions options, const PairRecognizers& pairs);

  // False positives and cost of `topology`; memoized. Thread-safe. With a
  // limit, recognition stops as soon as that many false positives are
  // counted (a topology the caller would reject anyway); whether it stops
  // depends only on the topology and the limit, never on timing.
  TopologyEvaluation Evaluate(const RelationTopology& topology,
                              int false_positive_limit = std::numeric_limits<int>::max());
  // The same whatever the tree height, not memoized: for the bounds of the
  // cost, which the complete topology sets even when its tree is too high.
  TopologyEvaluation EvaluateUnbounded(const RelationTopology& topology) const;
  // The same over a test set of its own, never memoized, regardless of
  // tree height: for reporting a final choice on configurations the search
  // did not see.
  TopologyEvaluation EvaluateOn(const RelationTopology& topology, const TestSet& test_set) const;

  SceneModel Build(const RelationTopology& topology) const;
  int evaluations() const;
  const TestSet& test_set() const { return test_set_; }
  // What each relation rejects on the test set; null with work_sample 0.
  const RelationRejections* rejections() const { return rejections_ ? &*rejections_ : nullptr; }

 private:
  TopologyEvaluation Measure(const RelationTopology& topology, const TestSet& test_set,
                             bool check_height,
                             int false_positive_limit = std::numeric_limits<int>::max()) const;
  // The same on the evaluator's own set, counting from the rejections.
  TopologyEvaluation Predict(const RelationTopology& topology, bool check_height,
                             int false_positive_limit = std::numeric_limits<int>::max()) const;

  std::string category_;
  const Tracks& tracks_;
  std::vector<ObjectSymmetry> symmetry_;
  RecognitionParameters parameters_;
  TestSet test_set_;
  EvaluatorOptions options_;
  std::optional<RelationRejections> rejections_;
  std::vector<TestConfiguration> scattered_;
  mutable std::mutex mutex_;
  std::map<std::vector<Relation>, TopologyEvaluation> memo_;
};

}  // namespace sightline::core
