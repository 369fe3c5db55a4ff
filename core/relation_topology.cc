#include "core/relation_topology.h"

#include <algorithm>

namespace sightline::core {

RelationTopology::RelationTopology(int object_count, std::vector<Relation> relations)
    : object_count_(object_count), relations_(std::move(relations)) {
  for (Relation& r : relations_) {
    if (r.a > r.b) std::swap(r.a, r.b);
  }
  std::sort(relations_.begin(), relations_.end());
  relations_.erase(std::unique(relations_.begin(), relations_.end()), relations_.end());
}

RelationTopology RelationTopology::Star(int object_count, int center) {
  std::vector<Relation> relations;
  for (int i = 0; i < object_count; ++i) {
    if (i != center) relations.push_back({center, i});
  }
  return RelationTopology(object_count, std::move(relations));
}

RelationTopology RelationTopology::Complete(int object_count) {
  std::vector<Relation> relations;
  for (int a = 0; a < object_count; ++a) {
    for (int b = a + 1; b < object_count; ++b) relations.push_back({a, b});
  }
  return RelationTopology(object_count, std::move(relations));
}

int RelationTopology::Degree(int object) const {
  return static_cast<int>(
      std::count_if(relations_.begin(), relations_.end(),
                    [&](const Relation& r) { return r.a == object || r.b == object; }));
}

bool RelationTopology::Contains(int a, int b) const {
  if (a > b) std::swap(a, b);
  return std::binary_search(relations_.begin(), relations_.end(), Relation{a, b});
}

bool RelationTopology::IsValid() const {
  return std::all_of(relations_.begin(), relations_.end(), [&](const Relation& r) {
    return r.a >= 0 && r.b < object_count_ && r.a != r.b;
  });
}

bool RelationTopology::IsConnected() const {
  if (object_count_ <= 1) return true;
  std::vector<bool> seen(object_count_, false);
  std::vector<int> stack = {0};
  seen[0] = true;
  int reached = 1;
  while (!stack.empty()) {
    const int node = stack.back();
    stack.pop_back();
    for (const Relation& r : relations_) {
      const int other = r.a == node ? r.b : (r.b == node ? r.a : -1);
      if (other >= 0 && !seen[other]) {
        seen[other] = true;
        ++reached;
        stack.push_back(other);
      }
    }
  }
  return reached == object_count_;
}

}  // namespace sightline::core
