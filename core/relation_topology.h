#pragma once
// Which object pairs a scene model relates: a connected graph over the
// objects of a category. Relations are unordered pairs (a < b), kept sorted
// in the order (0,1), (0,2), ..., (1,2), ... used for relation indices.

#include <string>
#include <utility>
#include <vector>

namespace sightline::core {

struct Relation {
  int a = 0;
  int b = 0;
  friend bool operator==(const Relation&, const Relation&) = default;
  friend auto operator<=>(const Relation&, const Relation&) = default;
};

class RelationTopology {
 public:
  RelationTopology() = default;
  // Normalizes each pair to a < b, sorts and removes duplicates. Pairs must
  // name objects in [0, object_count) and differ (checked by IsValid).
  RelationTopology(int object_count, std::vector<Relation> relations);

  static RelationTopology Star(int object_count, int center);
  static RelationTopology Complete(int object_count);

  int object_count() const { return object_count_; }
  const std::vector<Relation>& relations() const { return relations_; }
  int Degree(int object) const;
  bool Contains(int a, int b) const;

  // Every pair names two different existing objects.
  bool IsValid() const;
  // Every object is reachable from object 0 (a single object is connected).
  bool IsConnected() const;

  friend bool operator==(const RelationTopology&, const RelationTopology&) = default;

 private:
  int object_count_ = 0;
  std::vector<Relation> relations_;
};

}  // namespace sightline::core
