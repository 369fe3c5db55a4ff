#include "core/topology_selection/pair_recognizers.h"

#include <algorithm>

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

bool Is(const ObjectObservation& object, const Tracks::Key& key) {
  return object.type == key.type && object.id == key.id;
}

}  // namespace

PairRecognizers::PairRecognizers(const Tracks& tracks, const std::vector<ObjectSymmetry>& symmetry,
                                 const RecognitionParameters& parameters, int threads)
    : objects_(tracks.objects) {
  const int n = static_cast<int>(tracks.objects.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (tracks.CoOccurrences(a, b) > 0) pairs_.push_back({a, b});
    }
  }
  recognizers_.resize(pairs_.size());
  ParallelFor(static_cast<int>(pairs_.size()), threads, [&](int p) {
    const auto [a, b] = pairs_[p];
    recognizers_[p] = std::make_unique<SceneRecognizer>(
        BuildIsmTree("pair", PairTracks(tracks, a, b), {symmetry[a], symmetry[b]},
                     RelationTopology::Complete(2), parameters),
        /*judging=*/true);
  });
}

bool PairRecognizers::Rejects(int p, const std::vector<ObjectObservation>& objects,
                              double threshold, long long& work) const {
  const Tracks::Key& a = objects_[pairs_[p].a];
  const Tracks::Key& b = objects_[pairs_[p].b];
  std::vector<ObjectObservation> both;
  for (const ObjectObservation& object : objects) {
    if (Is(object, a) || Is(object, b)) both.push_back(object);
  }
  return !Accepts(*recognizers_[p], both, threshold, work);
}

bool PairRecognizers::AcceptsAll(const std::vector<ObjectObservation>& objects,
                                 double threshold) const {
  const int n = static_cast<int>(objects_.size());
  for (const Tracks::Key& key : objects_) {
    if (std::none_of(objects.begin(), objects.end(),
                     [&](const ObjectObservation& object) { return Is(object, key); }))
      return false;
  }
  // All objects are present: every pair must have been seen together.
  if (pairs_.size() != static_cast<size_t>(n) * (n - 1) / 2) return false;
  long long work = 0;
  for (size_t p = 0; p < pairs_.size(); ++p) {
    if (Rejects(static_cast<int>(p), objects, threshold, work)) return false;
  }
  return true;
}

}  // namespace sightline::core
