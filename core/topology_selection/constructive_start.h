#pragma once
// A start for the topology search built from what each relation rejects on
// its own (relation_rejections.h): the spanning tree of the most rejecting
// relations, then, one at a time, the relation rejecting most of what the
// topology so far still accepts.

#include <vector>

#include "core/relation_topology.h"
#include "core/topology_selection/neighbourhood.h"
#include "core/topology_selection/relation_rejections.h"

namespace sightline::core {

struct ConstructiveStep {
  RelationTopology topology;
  int predicted_false_positives = 0;  // on the rejections' test set
};

// The spanning tree, then each topology with one relation more, until no
// relation rejects what the last one accepts. Empty when the universe does
// not connect the objects.
std::vector<ConstructiveStep> ConstructiveSequence(const RelationRejections& rejections,
                                                   const RelationUniverse& universe);

}  // namespace sightline::core
