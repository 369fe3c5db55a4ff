#include "core/topology_selection/neighbourhood.h"

#include <algorithm>
#include <numeric>

namespace sightline::core {

RelationUniverse RelationUniverse::AllPairs(int object_count) {
  return {object_count, RelationTopology::Complete(object_count).relations()};
}

std::vector<RelationTopology> Successors(const RelationTopology& topology,
                                         const RelationUniverse& universe) {
  const std::vector<Relation>& present = topology.relations();
  std::vector<Relation> absent;
  for (const Relation& r : universe.relations) {
    if (!topology.Contains(r.a, r.b)) absent.push_back(r);
  }
  const int n = topology.object_count();
  std::vector<RelationTopology> successors;
  auto keep = [&](std::vector<Relation> relations) {
    RelationTopology candidate(n, std::move(relations));
    if (candidate.IsConnected()) successors.push_back(std::move(candidate));
  };
  auto without = [](std::vector<Relation> relations, const Relation& r) {
    std::erase(relations, r);
    return relations;
  };
  for (const Relation& r : present) keep(without(present, r));
  for (const Relation& u : absent) {
    std::vector<Relation> added = present;
    added.push_back(u);
    keep(added);
    for (const Relation& r : present) keep(without(added, r));
  }
  return successors;
}

std::vector<RelationTopology> SampleNeighbours(std::vector<RelationTopology> candidates, int count,
                                               std::mt19937_64& rng) {
  if (count < 0 || count >= static_cast<int>(candidates.size())) return candidates;
  std::vector<int> indices(candidates.size());
  std::iota(indices.begin(), indices.end(), 0);
  std::vector<int> chosen;
  std::sample(indices.begin(), indices.end(), std::back_inserter(chosen), count, rng);
  std::vector<RelationTopology> sample;
  for (int i : chosen) sample.push_back(std::move(candidates[i]));
  return sample;
}

RelationTopology RandomConnectedTopology(const RelationUniverse& universe, std::mt19937_64& rng) {
  std::bernoulli_distribution coin(0.5);
  while (true) {
    std::vector<Relation> relations;
    for (const Relation& r : universe.relations) {
      if (coin(rng)) relations.push_back(r);
    }
    RelationTopology topology(universe.object_count, std::move(relations));
    if (topology.IsConnected()) return topology;
  }
}

}  // namespace sightline::core
