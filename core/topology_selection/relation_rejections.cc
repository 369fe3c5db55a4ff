#include "core/topology_selection/relation_rejections.h"

#include <bit>

#include "core/ism_tree_builder.h"
#include "core/parallel_for.h"
#include "core/scene_recognizer.h"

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

std::vector<uint64_t> Rejections(const SceneRecognizer& pair, const Tracks::Key& a,
                                 const Tracks::Key& b,
                                 const std::vector<TestConfiguration>& configurations,
                                 double threshold) {
  std::vector<uint64_t> bits((configurations.size() + 63) / 64, 0);
  long long work = 0;
  for (size_t c = 0; c < configurations.size(); ++c) {
    std::vector<ObjectObservation> both;
    for (const ObjectObservation& object : configurations[c].objects) {
      if ((object.type == a.type && object.id == a.id) ||
          (object.type == b.type && object.id == b.id))
        both.push_back(object);
    }
    if (!Accepts(pair, both, threshold, work)) bits[c / 64] |= uint64_t{1} << (c % 64);
  }
  return bits;
}

int Count(const std::vector<uint64_t>& bits) {
  int count = 0;
  for (uint64_t word : bits) count += std::popcount(word);
  return count;
}

}  // namespace

RelationRejections::RelationRejections(const Tracks& tracks,
                                       const std::vector<ObjectSymmetry>& symmetry,
                                       const RecognitionParameters& parameters,
                                       const TestSet& test_set, double confidence_threshold,
                                       int threads)
    : object_count_(static_cast<int>(tracks.objects.size())),
      invalid_count_(static_cast<int>(test_set.invalid.size())),
      valid_count_(static_cast<int>(test_set.valid.size())) {
  const int n = object_count_;
  invalid_.assign(n * n, Bits((invalid_count_ + 63) / 64, 0));
  valid_.assign(n * n, Bits((valid_count_ + 63) / 64, 0));
  std::vector<Relation> pairs;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (tracks.CoOccurrences(a, b) > 0) pairs.push_back({a, b});
    }
  }
  ParallelFor(static_cast<int>(pairs.size()), threads, [&](int p) {
    const auto [a, b] = pairs[p];
    const SceneRecognizer pair(BuildIsmTree("pair", PairTracks(tracks, a, b),
                                            {symmetry[a], symmetry[b]},
                                            RelationTopology::Complete(2), parameters));
    invalid_[a * n + b] = Rejections(pair, tracks.objects[a], tracks.objects[b], test_set.invalid,
                                     confidence_threshold);
    valid_[a * n + b] = Rejections(pair, tracks.objects[a], tracks.objects[b], test_set.valid,
                                   confidence_threshold);
  });
}

const RelationRejections::Bits* RelationRejections::InvalidOf(const Relation& relation) const {
  return &invalid_[relation.a * object_count_ + relation.b];
}

RelationRejections::Bits RelationRejections::AcceptedInvalid(
    const RelationTopology& topology) const {
  Bits accepted((invalid_count_ + 63) / 64, ~uint64_t{0});
  if (invalid_count_ % 64 != 0) accepted.back() = (uint64_t{1} << (invalid_count_ % 64)) - 1;
  for (const Relation& relation : topology.relations()) {
    const Bits& rejected = *InvalidOf(relation);
    for (size_t w = 0; w < accepted.size(); ++w) accepted[w] &= ~rejected[w];
  }
  return accepted;
}

int RelationRejections::FalsePositives(const RelationTopology& topology) const {
  return Count(AcceptedInvalid(topology));
}

int RelationRejections::FalseNegatives(const RelationTopology& topology) const {
  Bits rejected((valid_count_ + 63) / 64, 0);
  for (const Relation& relation : topology.relations()) {
    const Bits& by = valid_[relation.a * object_count_ + relation.b];
    for (size_t w = 0; w < rejected.size(); ++w) rejected[w] |= by[w];
  }
  return Count(rejected);
}

int RelationRejections::NewlyRejected(const RelationTopology& topology,
                                      const Relation& relation) const {
  const Bits accepted = AcceptedInvalid(topology);
  const Bits& rejected = *InvalidOf(relation);
  int count = 0;
  for (size_t w = 0; w < accepted.size(); ++w) count += std::popcount(accepted[w] & rejected[w]);
  return count;
}

int RelationRejections::Rejected(const Relation& relation) const {
  return Count(*InvalidOf(relation));
}

}  // namespace sightline::core
