#include "core/topology_selection/relation_rejections.h"

#include <bit>

#include "core/parallel_for.h"

namespace sightline::core {
namespace {

int Count(const std::vector<uint64_t>& bits) {
  int count = 0;
  for (uint64_t word : bits) count += std::popcount(word);
  return count;
}

}  // namespace

RelationRejections::RelationRejections(const PairRecognizers& pairs, const TestSet& test_set,
                                       double confidence_threshold, int threads,
                                       const Interruption& interruption)
    : object_count_(pairs.object_count()),
      invalid_count_(static_cast<int>(test_set.invalid.size())),
      valid_count_(static_cast<int>(test_set.valid.size())) {
  const int n = object_count_;
  invalid_.assign(n * n, Bits((invalid_count_ + 63) / 64, 0));
  valid_.assign(n * n, Bits((valid_count_ + 63) / 64, 0));
  auto slots_of = [&](const std::vector<TestConfiguration>& configurations) {
    std::vector<std::vector<int>> slots;
    for (const TestConfiguration& c : configurations) slots.push_back(pairs.Slots(c.objects));
    return slots;
  };
  const std::vector<std::vector<int>> invalid_slots = slots_of(test_set.invalid);
  const std::vector<std::vector<int>> valid_slots = slots_of(test_set.valid);
  auto rejections = [&](int p, const std::vector<TestConfiguration>& configurations,
                        const std::vector<std::vector<int>>& slots) {
    Bits bits((configurations.size() + 63) / 64, 0);
    long long work = 0;
    for (size_t c = 0; c < configurations.size() && !interruption.Interrupted(); ++c) {
      if (pairs.Rejects(p, configurations[c].objects, slots[c], confidence_threshold, work))
        bits[c / 64] |= uint64_t{1} << (c % 64);
    }
    return bits;
  };
  ParallelFor(static_cast<int>(pairs.pairs().size()), threads, [&](int p) {
    if (interruption.Interrupted()) return;
    const auto [a, b] = pairs.pairs()[p];
    invalid_[a * n + b] = rejections(p, test_set.invalid, invalid_slots);
    valid_[a * n + b] = rejections(p, test_set.valid, valid_slots);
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
