#include "core/topology_selection/pair_recognizers.h"

#include <algorithm>
#include <string_view>
#include <unordered_map>

#include "core/ism_tree_builder.h"
#include "core/parallel_for.h"
#include "core/topology_selection/test_set.h"

namespace sightline::core {
namespace {

// The two objects' tracks alone, as a scene of their own.
Tracks PairTracks(const Tracks& tracks, int a, int b) {
  Tracks pair;
  pair.objects = {tracks.objects[a], tracks.objects[b]};
  pair.poses = {tracks.poses[a], tracks.poses[b]};
  pair.snapshot_count = tracks.snapshot_count;
  return pair;
}

}  // namespace

PairRecognizers::PairRecognizers(const Tracks& tracks, const std::vector<ObjectSymmetry>& symmetry,
                                 const RecognitionParameters& parameters, int threads,
                                 const Interruption& interruption)
    : objects_(tracks.objects) {
  const int n = static_cast<int>(tracks.objects.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (tracks.CoOccurrences(a, b) > 0) pairs_.push_back({a, b});
    }
  }
  recognizers_.resize(pairs_.size());
  ParallelFor(static_cast<int>(pairs_.size()), threads, [&](int p) {
    if (interruption.Interrupted()) return;
    const auto [a, b] = pairs_[p];
    recognizers_[p] = std::make_unique<SceneRecognizer>(
        BuildIsmTree("pair", PairTracks(tracks, a, b), {symmetry[a], symmetry[b]},
                     RelationTopology::Complete(2), parameters),
        /*judging=*/true);
  });
}

std::vector<int> PairRecognizers::Slots(const std::vector<ObjectObservation>& objects) const {
  std::vector<int> slots(objects_.size(), -1);
  std::unordered_map<std::string_view, std::vector<int>> tracks_of_type;
  for (size_t j = 0; j < objects_.size(); ++j)
    tracks_of_type[objects_[j].type].push_back(static_cast<int>(j));
  for (size_t i = 0; i < objects.size(); ++i) {
    const auto it = tracks_of_type.find(objects[i].type);
    if (it == tracks_of_type.end()) continue;
    for (int j : it->second) {
      if (objects_[j].id == objects[i].id && slots[j] < 0) slots[j] = static_cast<int>(i);
    }
  }
  return slots;
}

bool PairRecognizers::Rejects(int p, const std::vector<ObjectObservation>& objects,
                              const std::vector<int>& slots, double threshold,
                              long long& work) const {
  std::vector<ObjectObservation> both;
  for (int track : {pairs_[p].a, pairs_[p].b}) {
    if (slots[track] >= 0) both.push_back(objects[slots[track]]);
  }
  return !Accepts(*recognizers_[p], both, threshold, work);
}

bool PairRecognizers::AcceptsAll(const std::vector<ObjectObservation>& objects, double threshold,
                                 const Interruption& interruption) const {
  const int n = static_cast<int>(objects_.size());
  const std::vector<int> slots = Slots(objects);
  if (std::find(slots.begin(), slots.end(), -1) != slots.end()) return false;
  // All objects are present: every pair must have been seen together.
  if (pairs_.size() != static_cast<size_t>(n) * (n - 1) / 2) return false;
  long long work = 0;
  for (size_t p = 0; p < pairs_.size(); ++p) {
    if (interruption.Interrupted()) return false;
    if (Rejects(static_cast<int>(p), objects, slots, threshold, work)) return false;
  }
  return true;
}

}  // namespace sightline::core
