#pragma once
// What each relation rejects on its own (issue 17). Recognition judges every
// member against its ISM's reference object as seen, and a relation between
// a symmetric and an asymmetric object the same whichever is the reference,
// so a tree rejects a configuration exactly when one of its relations does
// alone. One two-object recognition per co-occurring pair and configuration
// then gives every topology's false positives and negatives on that test
// set by set operations, without building the topology's tree.

#include <cstdint>
#include <vector>

#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/topology_selection/pair_recognizers.h"
#include "core/topology_selection/test_set.h"
#include "core/tracks.h"

namespace sightline::core {

class RelationRejections {
 public:
  // Pairs never seen together reject nothing. Incomplete once
  // `interruption` is (check it afterwards).
  RelationRejections(const PairRecognizers& pairs, const TestSet& test_set,
                     double confidence_threshold, int threads,
                     const Interruption& interruption = {});

  int FalsePositives(const RelationTopology& topology) const;  // invalid ones none rejects
  int FalseNegatives(const RelationTopology& topology) const;  // valid ones one rejects

  // Invalid configurations `relation` rejects that none of `topology` does.
  int NewlyRejected(const RelationTopology& topology, const Relation& relation) const;
  int Rejected(const Relation& relation) const;  // invalid ones it rejects

 private:
  using Bits = std::vector<uint64_t>;
  const Bits* InvalidOf(const Relation& relation) const;
  Bits AcceptedInvalid(const RelationTopology& topology) const;

  int object_count_ = 0;
  int invalid_count_ = 0;
  int valid_count_ = 0;
  // Per pair (a * n + b, a < b): rejected invalid and valid configurations.
  std::vector<Bits> invalid_;
  std::vector<Bits> valid_;
};

}  // namespace sightline::core
