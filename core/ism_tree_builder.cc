#include "core/ism_tree_builder.h"

#include <algorithm>
#include <numeric>
#include <optional>

#include "core/symmetry.h"

namespace sightline::core {
namespace {

// A star of the topology: a reference and the objects it keeps relations to.
struct Cluster {
  int reference = 0;
  int level = 0;
  std::vector<int> children;  // the reference first, then partners in relation order
};

// Objects by degree (descending), ties by type + id, as the original orders them.
std::vector<int> DegreeOrder(const Tracks& tracks, const RelationTopology& topology) {
  std::vector<int> order(tracks.objects.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> degree(order.size());
  for (int i : order) degree[i] = topology.Degree(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (degree[a] != degree[b]) return degree[a] > degree[b];
    return tracks.objects[a].type + tracks.objects[a].id <
           tracks.objects[b].type + tracks.objects[b].id;
  });
  return order;
}

std::vector<Cluster> BuildClusters(const std::vector<int>& order,
                                   const RelationTopology& topology) {
  std::vector<Relation> remaining = topology.relations();
  std::vector<Cluster> clusters;
  Cluster next{order.front(), 0, {}};
  while (!remaining.empty()) {
    Cluster cluster = next;
    cluster.children.push_back(cluster.reference);
    std::erase_if(remaining, [&](const Relation& r) {
      if (r.a != cluster.reference && r.b != cluster.reference) return false;
      cluster.children.push_back(r.a == cluster.reference ? r.b : r.a);
      return true;
    });
    clusters.push_back(std::move(cluster));
    if (remaining.empty()) break;

    // The next reference: the first object in degree order that still has
    // relations and already belongs to a cluster; one level below the
    // shallowest such cluster.
    auto has_relations = [&](int object) {
      return std::any_of(remaining.begin(), remaining.end(),
                         [&](const Relation& r) { return r.a == object || r.b == object; });
    };
    std::optional<Cluster> found;
    for (int object : order) {
      if (!has_relations(object)) continue;
      for (const Cluster& c : clusters) {
        if (std::find(c.children.begin(), c.children.end(), object) == c.children.end()) continue;
        if (!found || c.level + 1 < found->level) found = Cluster{object, c.level + 1, {}};
      }
      if (found) break;
    }
    // A connected topology always has one; otherwise keep going from the
    // first object that still has relations so nothing is dropped.
    if (!found) {
      for (int object : order) {
        if (has_relations(object)) {
          found = Cluster{object, 0, {}};
          break;
        }
      }
    }
    next = *found;
  }
  std::stable_sort(clusters.begin(), clusters.end(),
                   [](const Cluster& a, const Cluster& b) { return a.level < b.level; });
  return clusters;
}

// Depth-first nesting of clusters into ISMs.
class TreeNester {
 public:
  TreeNester(const std::string& category, const std::vector<Cluster>& clusters)
      : category_(category), clusters_(clusters), consumed_(clusters.size(), false) {}

  // Returns the ISM index for `object` if it heads an unconsumed cluster,
  // else -1 (a leaf). Fills isms in pre-order.
  int Nest(int object, int parent, std::vector<Ism>& isms) {
    int cluster_index = -1;
    for (size_t c = 0; c < clusters_.size(); ++c) {
      if (!consumed_[c] && clusters_[c].reference == object) {
        cluster_index = static_cast<int>(c);
        break;
      }
    }
    if (cluster_index < 0) return -1;
    consumed_[cluster_index] = true;

    const int ism_index = static_cast<int>(isms.size());
    isms.push_back(Ism{});
    isms[ism_index].name =
        ism_index == 0 ? category_ : category_ + "_sub" + std::to_string(ism_index - 1);
    isms[ism_index].reference_object = object;
    isms[ism_index].parent = parent;

    int leaves = 0;
    for (int child : clusters_[cluster_index].children) {
      // A child already placed in an earlier cluster stays a leaf here, which
      // keeps the tree finite and every cluster expanded exactly once.
      bool leaf_only = false;
      for (int c = 0; c < cluster_index; ++c) {
        const auto& ch = clusters_[c].children;
        if (std::find(ch.begin(), ch.end(), child) != ch.end()) leaf_only = true;
      }
      const int sub = leaf_only ? -1 : Nest(child, ism_index, isms);
      IsmMember member;
      member.object = child;
      member.sub_ism = sub;
      leaves += sub >= 0 ? isms[sub].leaf_count : 1;
      isms[ism_index].members.push_back(std::move(member));
    }
    isms[ism_index].leaf_count = leaves;
    return ism_index;
  }

 private:
  const std::string& category_;
  const std::vector<Cluster>& clusters_;
  std::vector<bool> consumed_;
};

// Anchor candidates of a symmetric reference, most useful first: objects
// with full orientation, then those seen together with the reference most
// often, then those farthest from its axis (their direction is most stable).
std::vector<int> AnchorCandidates(const Ism& ism, const Tracks& tracks,
                                  const std::vector<ObjectSymmetry>& symmetry) {
  const int ref = ism.reference_object;
  struct Candidate {
    int object;
    bool symmetric;
    int together;
    double distance;
  };
  std::vector<Candidate> candidates;
  for (const IsmMember& m : ism.members) {
    if (m.object == ref) continue;
    double distance = 0.0;
    int together = 0;
    for (int t = 0; t < tracks.snapshot_count; ++t) {
      const auto& pr = tracks.poses[ref][t];
      const auto& pm = tracks.poses[m.object][t];
      if (!pr || !pm) continue;
      ++together;
      distance += (pm->translation() - pr->translation()).norm();
    }
    candidates.push_back({m.object, IsSymmetric(symmetry[m.object]), together,
                          together > 0 ? distance / together : 0.0});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) {
                     if (a.symmetric != b.symmetric) return !a.symmetric;
                     if (a.together != b.together) return a.together > b.together;
                     return a.distance > b.distance;
                   });
  std::vector<int> objects;
  for (const Candidate& c : candidates) objects.push_back(c.object);
  return objects;
}

// T_world_frame of an ISM's reference in snapshot t, if it can be formed.
std::optional<Eigen::Isometry3d> ReferenceFrame(int ref, const ObjectSymmetry& ref_symmetry,
                                                const std::vector<int>& anchors,
                                                const Tracks& tracks, int t) {
  const auto& pose = tracks.poses[ref][t];
  if (!pose) return std::nullopt;
  if (!IsSymmetric(ref_symmetry)) return *pose;
  for (int anchor : anchors) {
    const auto& anchor_pose = tracks.poses[anchor][t];
    if (!anchor_pose) continue;
    if (auto frame = AnchoredFrame(*pose, ref_symmetry, anchor_pose->translation())) return frame;
  }
  return std::nullopt;
}

}  // namespace

SceneModel BuildIsmTree(const std::string& category, const Tracks& tracks,
                        const std::vector<ObjectSymmetry>& symmetry,
                        const RelationTopology& topology, const RecognitionParameters& parameters) {
  SceneModel model;
  model.category = category;
  model.topology = topology;
  model.parameters = parameters;
  for (size_t i = 0; i < tracks.objects.size(); ++i) {
    model.objects.push_back({tracks.objects[i].type, tracks.objects[i].id, symmetry[i]});
  }

  const std::vector<int> order = DegreeOrder(tracks, topology);
  const std::vector<Cluster> clusters = BuildClusters(order, topology);
  TreeNester(category, clusters).Nest(clusters.front().reference, -1, model.isms);

  // Frames per ISM and snapshot; a sub-scene member's pose is its ISM's frame.
  const int n_isms = static_cast<int>(model.isms.size());
  std::vector<std::vector<std::optional<Eigen::Isometry3d>>> frames(n_isms);
  for (int i = 0; i < n_isms; ++i) {
    Ism& ism = model.isms[i];
    const ObjectSymmetry& ref_symmetry = symmetry[ism.reference_object];
    std::vector<int> anchors;
    if (IsSymmetric(ref_symmetry)) {
      anchors = AnchorCandidates(ism, tracks, symmetry);
      ism.anchor_object = anchors.empty() ? -1 : anchors.front();
    }
    for (int t = 0; t < tracks.snapshot_count; ++t) {
      frames[i].push_back(ReferenceFrame(ism.reference_object, ref_symmetry, anchors, tracks, t));
    }
  }
  for (int i = 0; i < n_isms; ++i) {
    for (IsmMember& member : model.isms[i].members) {
      for (int t = 0; t < tracks.snapshot_count; ++t) {
        const auto& frame = frames[i][t];
        const auto& node =
            member.is_sub_scene() ? frames[member.sub_ism][t] : tracks.poses[member.object][t];
        if (frame && node) member.relations.push_back(frame->inverse(Eigen::Isometry) * *node);
      }
    }
  }
  return model;
}

}  // namespace sightline::core
