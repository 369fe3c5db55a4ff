#include "core/tracks.h"

namespace sightline::core {

int Tracks::Find(const std::string& type, const std::string& id) const {
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].type == type && objects[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int Tracks::Seen(int object) const {
  int n = 0;
  for (const auto& pose : poses[object]) n += pose.has_value();
  return n;
}

int Tracks::CoOccurrences(int a, int b) const {
  int n = 0;
  for (int t = 0; t < snapshot_count; ++t) n += poses[a][t].has_value() && poses[b][t].has_value();
  return n;
}

Tracks MakeTracks(const std::vector<Snapshot>& snapshots) {
  Tracks tracks;
  for (const Snapshot& snapshot : snapshots) {
    if (snapshot.objects.empty()) continue;
    const int t = tracks.snapshot_count++;
    for (auto& track : tracks.poses) track.emplace_back();
    for (const ObjectObservation& o : snapshot.objects) {
      int index = tracks.Find(o.type, o.id);
      if (index < 0) {
        index = static_cast<int>(tracks.objects.size());
        tracks.objects.push_back({o.type, o.id});
        tracks.poses.emplace_back(t + 1);
      }
      auto& slot = tracks.poses[index][t];
      if (!slot) slot = o.pose;
    }
  }
  return tracks;
}

int ChooseReferenceObject(const Tracks& tracks) {
  int best = 0;
  int best_seen = -1;
  double best_movement = 0.0;
  for (int i = 0; i < static_cast<int>(tracks.objects.size()); ++i) {
    const int seen = tracks.Seen(i);
    double movement = 0.0;
    const Eigen::Isometry3d* last = nullptr;
    for (const auto& pose : tracks.poses[i]) {
      if (!pose) continue;
      if (last) movement += (pose->translation() - last->translation()).norm();
      last = &*pose;
    }
    if (seen > best_seen || (seen == best_seen && movement < best_movement)) {
      best = i;
      best_seen = seen;
      best_movement = movement;
    }
  }
  return best;
}

}  // namespace sightline::core
