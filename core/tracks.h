#pragma once
// Object trajectories over the snapshots of a demonstration (ism.md §1.2).

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/scene_object.h"

namespace sightline::core {

struct Tracks {
  struct Key {
    std::string type;
    std::string id;
    friend bool operator==(const Key&, const Key&) = default;
  };
  std::vector<Key> objects;  // in order of first appearance
  // poses[object][snapshot]; nullopt where the object was not seen.
  std::vector<std::vector<std::optional<Eigen::Isometry3d>>> poses;
  int snapshot_count = 0;

  int Find(const std::string& type, const std::string& id) const;  // -1 if absent
  int Seen(int object) const;  // snapshots the object was seen in
  int CoOccurrences(int a, int b) const;
};

// One track per distinct (type, id) in order of first appearance. Empty
// snapshots are dropped; a repeated (type, id) within one snapshot keeps the
// first (the server rejects such input before it gets here).
Tracks MakeTracks(const std::vector<Snapshot>& snapshots);

// At most `max_snapshots` of the snapshots, evenly spaced, plus for every
// pair of objects seen together only in snapshots left out the first that
// shows them together: the same objects, in the same order, with the same
// pairs seen together. All of them when there are no more.
Tracks Thinned(const Tracks& tracks, int max_snapshots);

// The object seen in the most snapshots; on a tie the one that moved least
// (sum of distances between consecutive sightings), then the first.
int ChooseReferenceObject(const Tracks& tracks);

}  // namespace sightline::core
