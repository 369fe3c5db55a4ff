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

Tracks Thinned(const Tracks& tracks, int max_snapshots) {
  const int total = tracks.snapshot_count;
  if (max_snapshots <= 0 || total <= max_snapshots) return tracks;
  std::vector<bool> kept(total, false);
  for (int k = 0; k < max_snapshots; ++k)
    kept[static_cast<long long>(k) * total / max_snapshots] = true;
  const int n = static_cast<int>(tracks.objects.size());
  auto together = [&](int a, int b, int t) { return tracks.poses[a][t] && tracks.poses[b][t]; };
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      int first = -1;
      bool shown = false;
      for (int t = 0; t < total && !shown; ++t) {
        if (!together(a, b, t)) continue;
        if (first < 0) first = t;
        shown = kept[t];
      }
      if (!shown && first >= 0) kept[first] = true;
    }
  }
  Tracks thinned;
  thinned.objects = tracks.objects;
  thinned.poses.resize(n);
  for (int t = 0; t < total; ++t) {
    if (!kept[t]) continue;
    ++thinned.snapshot_count;
    for (int i = 0; i < n; ++i) thinned.poses[i].push_back(tracks.poses[i][t]);
  }
  return thinned;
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
