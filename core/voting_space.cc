#include "core/voting_space.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sightline::core {
namespace {

// 21 bits per axis (z lowest): +-10^6 bins, i.e. +-100 km at 0.1 m bins.
constexpr int kAxisBits = 21;
constexpr int64_t kOffset = int64_t{1} << (kAxisBits - 1);
constexpr int64_t kFieldMax = (int64_t{1} << kAxisBits) - 1;

int64_t PackKey(const Eigen::Vector3i& bin) {
  return (((bin.x() + kOffset) & kFieldMax) << (2 * kAxisBits)) |
         (((bin.y() + kOffset) & kFieldMax) << kAxisBits) | ((bin.z() + kOffset) & kFieldMax);
}

Eigen::Vector3i UnpackKey(int64_t key) {
  return {static_cast<int>(((key >> (2 * kAxisBits)) & kFieldMax) - kOffset),
          static_cast<int>(((key >> kAxisBits) & kFieldMax) - kOffset),
          static_cast<int>((key & kFieldMax) - kOffset)};
}

}  // namespace

Eigen::Vector3i VotingSpace::BinOf(const Eigen::Vector3d& position) const {
  const Eigen::Vector3d scaled = position * inverse_bin_size_;
  return {static_cast<int>(std::floor(scaled.x() + 0.5 + 1e-6)),
          static_cast<int>(std::floor(scaled.y() + 0.5 + 1e-6)),
          static_cast<int>(std::floor(scaled.z() + 0.5 + 1e-6))};
}

void VotingSpace::Reset(double bin_size) {
  inverse_bin_size_ = 1.0 / bin_size;
  entries_.clear();
  sorted_votes_.clear();
  table_keys_.clear();
  bins_.clear();
}

void VotingSpace::Add(const Eigen::Vector3d& position, int vote) {
  entries_.emplace_back(PackKey(BinOf(position)), vote);
}

size_t VotingSpace::SlotOf(int64_t key) const {
  const size_t mask = table_keys_.size() - 1;
  // Fibonacci hashing: the product's top bits.
  size_t slot = static_cast<size_t>(static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull >> shift_);
  while (table_keys_[slot] != kEmpty && table_keys_[slot] != key) slot = (slot + 1) & mask;
  return slot;
}

const std::vector<VotingSpace::Bin>& VotingSpace::Bins() {
  size_t capacity = 16;
  shift_ = 60;
  while (capacity < 2 * entries_.size()) {
    capacity *= 2;
    --shift_;
  }
  table_keys_.assign(capacity, kEmpty);
  table_bins_.resize(capacity);
  keys_of_bins_.clear();
  counts_.clear();
  bin_of_entry_.resize(entries_.size());
  for (size_t e = 0; e < entries_.size(); ++e) {
    const size_t slot = SlotOf(entries_[e].first);
    if (table_keys_[slot] == kEmpty) {
      table_keys_[slot] = entries_[e].first;
      table_bins_[slot] = static_cast<int>(keys_of_bins_.size());
      keys_of_bins_.push_back(entries_[e].first);
      counts_.push_back(0);
    }
    bin_of_entry_[e] = table_bins_[slot];
    ++counts_[table_bins_[slot]];
  }
  // Bins by key, so the order never depends on hashing.
  const size_t n_bins = keys_of_bins_.size();
  order_.resize(n_bins);
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(),
            [&](int a, int b) { return keys_of_bins_[a] < keys_of_bins_[b]; });
  rank_.resize(n_bins);
  begin_.assign(n_bins + 1, 0);
  for (size_t r = 0; r < n_bins; ++r) {
    rank_[order_[r]] = static_cast<int>(r);
    begin_[r + 1] = begin_[r] + counts_[order_[r]];
  }
  // Votes in insertion order within each bin.
  sorted_votes_.resize(entries_.size());
  next_.assign(begin_.begin(), begin_.end() - 1);
  for (size_t e = 0; e < entries_.size(); ++e)
    sorted_votes_[next_[rank_[bin_of_entry_[e]]]++] = entries_[e].second;
  bins_.clear();
  sorted_keys_.clear();
  for (size_t r = 0; r < n_bins; ++r) {
    sorted_keys_.push_back(keys_of_bins_[order_[r]]);
    bins_.push_back({UnpackKey(keys_of_bins_[order_[r]]),
                     std::span<const int>(sorted_votes_.data() + begin_[r],
                                          static_cast<size_t>(begin_[r + 1] - begin_[r]))});
  }
  for (size_t slot = 0; slot < capacity; ++slot) {
    if (table_keys_[slot] != kEmpty) table_bins_[slot] = rank_[table_bins_[slot]];
  }
  return bins_;
}

int VotingSpace::Find(const Eigen::Vector3i& index) const {
  if (table_keys_.empty()) return -1;
  const size_t slot = SlotOf(PackKey(index));
  return table_keys_[slot] == kEmpty ? -1 : table_bins_[slot];
}

uint64_t VotingSpace::OrAround(const Eigen::Vector3i& index,
                               std::span<const uint64_t> masks) const {
  uint64_t gathered = 0;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const int found = Find(index + Eigen::Vector3i(dx, dy, dz));
        if (found >= 0) gathered |= masks[found];
      }
    }
  }
  return gathered;
}

std::vector<uint64_t> VotingSpace::OrOverNeighbours(std::span<const uint64_t> masks) const {
  const size_t n = sorted_keys_.size();
  std::vector<uint64_t> gathered(n, 0);
  // A neighbour's key is the bin's plus a fixed offset only where no axis
  // field wraps; bins at the edge of the packed range take the lookups.
  const bool inside = std::all_of(sorted_keys_.begin(), sorted_keys_.end(), [](int64_t key) {
    for (int axis = 0; axis < 3; ++axis) {
      const int64_t field = (key >> (kAxisBits * axis)) & kFieldMax;
      if (field == 0 || field == kFieldMax) return false;
    }
    return true;
  });
  if (!inside) {
    for (size_t b = 0; b < n; ++b) gathered[b] = OrAround(bins_[b].index, masks);
    return gathered;
  }
  // For each shift in x and y, the three neighbours along z have
  // consecutive keys; the shifted keys grow with the bins', so one pointer
  // per shift walks the sorted keys once.
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      const int64_t shift = (int64_t{dx} << (2 * kAxisBits)) + (int64_t{dy} << kAxisBits);
      size_t p = 0;
      for (size_t b = 0; b < n; ++b) {
        const int64_t low = sorted_keys_[b] + shift - 1;
        while (p < n && sorted_keys_[p] < low) ++p;
        for (size_t q = p; q < n && sorted_keys_[q] <= low + 2; ++q) gathered[b] |= masks[q];
      }
    }
  }
  return gathered;
}

}  // namespace sightline::core
