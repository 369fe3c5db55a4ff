#pragma once
// Where a topology search may go from a topology (ism.md §8.5): remove one
// relation, add one, or exchange one for another, keeping all objects
// connected.

#include <random>
#include <vector>

#include "core/relation_topology.h"

namespace sightline::core {

// The relations a search may use: every pair of objects by default; pairs
// never seen together carry no information and are left out by the learner.
struct RelationUniverse {
  int object_count = 0;
  std::vector<Relation> relations;

  static RelationUniverse AllPairs(int object_count);
};

// Connected successors of `topology` in the original's order: all removals,
// then for each absent relation u, "add u" followed by every "add u, remove r".
std::vector<RelationTopology> Successors(const RelationTopology& topology,
                                         const RelationUniverse& universe);

// At most `count` of `candidates` (all when count < 0), drawn uniformly
// without replacement and kept in their original order. The original draws
// indices from a half-normal, which favours removals and the relations of the
// first objects; nothing in the method asks for that bias, so we do not.
std::vector<RelationTopology> SampleNeighbours(std::vector<RelationTopology> candidates, int count,
                                               std::mt19937_64& rng);

// Each relation of the universe present with probability 1/2, redrawn until
// connected. The universe itself must connect all objects.
RelationTopology RandomConnectedTopology(const RelationUniverse& universe, std::mt19937_64& rng);

}  // namespace sightline::core
