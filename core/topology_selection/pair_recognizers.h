#pragma once
// One two-object recognizer per pair of objects seen together (issue 17).
// A tree rejects a configuration exactly when one of its relations does
// alone, so these judge any topology's relations one by one, and together
// they label a configuration as the complete topology does, at the cost of
// n(n-1)/2 two-object recognitions instead of one recognition with the
// complete tree (which grows with every object: ~20 ms for 15 objects).

#include <memory>
#include <vector>

#include "core/interruption.h"
#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/scene_object.h"
#include "core/scene_recognizer.h"
#include "core/tracks.h"

namespace sightline::core {

class PairRecognizers {
 public:
  // Built for no pair once `interruption` is (check it afterwards).
  PairRecognizers(const Tracks& tracks, const std::vector<ObjectSymmetry>& symmetry,
                  const RecognitionParameters& parameters, int threads,
                  const Interruption& interruption = {});

  int object_count() const { return static_cast<int>(objects_.size()); }
  // The pairs seen together in at least one snapshot, a < b.
  const std::vector<Relation>& pairs() const { return pairs_; }

  // Where each track's object is in `objects` (-1: absent), for Rejects:
  // a configuration holds at most one object per track.
  std::vector<int> Slots(const std::vector<ObjectObservation>& objects) const;

  // Whether pair p's relation, alone, rejects `objects` (missing objects
  // reject: the pair then cannot be explained whole).
  bool Rejects(int p, const std::vector<ObjectObservation>& objects, const std::vector<int>& slots,
               double threshold, long long& work) const;

  // What the complete topology says at a threshold near 1 (test sets use
  // 0.99), where one missing object or rejected relation already falls
  // short: every object present, no pair rejecting, and no two objects
  // present that were never demonstrated together. False once
  // `interruption` is.
  bool AcceptsAll(const std::vector<ObjectObservation>& objects, double threshold,
                  const Interruption& interruption = {}) const;

 private:
  std::vector<Tracks::Key> objects_;
  std::vector<Relation> pairs_;
  std::vector<std::unique_ptr<SceneRecognizer>> recognizers_;  // per pair
};

}  // namespace sightline::core
