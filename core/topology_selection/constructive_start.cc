#include "core/topology_selection/constructive_start.h"

#include <algorithm>
#include <numeric>

namespace sightline::core {
namespace {

int Root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

std::vector<ConstructiveStep> ConstructiveSequence(const RelationRejections& rejections,
                                                   const RelationUniverse& universe) {
  const int n = universe.object_count;
  std::vector<Relation> order = universe.relations;
  std::stable_sort(order.begin(), order.end(), [&](const Relation& x, const Relation& y) {
    return rejections.Rejected(x) > rejections.Rejected(y);
  });
  // Kruskal, most rejecting first: the most rigid tree.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<Relation> chosen;
  for (const Relation& relation : order) {
    const int x = Root(parent, relation.a);
    const int y = Root(parent, relation.b);
    if (x == y) continue;
    parent[x] = y;
    chosen.push_back(relation);
  }
  if (static_cast<int>(chosen.size()) != n - 1) return {};

  std::vector<ConstructiveStep> steps;
  RelationTopology topology(n, chosen);
  steps.push_back({topology, rejections.FalsePositives(topology)});
  while (steps.back().predicted_false_positives > 0) {
    const Relation* best = nullptr;
    int best_gain = 0;
    for (const Relation& relation : universe.relations) {
      if (topology.Contains(relation.a, relation.b)) continue;
      const int gain = rejections.NewlyRejected(topology, relation);
      if (gain > best_gain) {
        best = &relation;
        best_gain = gain;
      }
    }
    if (best == nullptr) break;
    chosen.push_back(*best);
    topology = RelationTopology(n, chosen);
    steps.push_back({topology, rejections.FalsePositives(topology)});
  }
  return steps;
}

}  // namespace sightline::core
