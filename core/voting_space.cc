#include "core/voting_space.h"

#include <algorithm>
#include <cmath>

namespace sightline::core {
namespace {

// 21 bits per axis: +-10^6 bins, i.e. +-100 km at 0.1 m bins.
int64_t PackKey(const Eigen::Vector3i& bin) {
  constexpr int64_t kOffset = 1 << 20;
  constexpr int64_t kMask = (int64_t{1} << 21) - 1;
  return (((bin.x() + kOffset) & kMask) << 42) | (((bin.y() + kOffset) & kMask) << 21) |
         ((bin.z() + kOffset) & kMask);
}

Eigen::Vector3i UnpackKey(int64_t key) {
  constexpr int64_t kOffset = 1 << 20;
  constexpr int64_t kMask = (int64_t{1} << 21) - 1;
  return {static_cast<int>(((key >> 42) & kMask) - kOffset),
          static_cast<int>(((key >> 21) & kMask) - kOffset),
          static_cast<int>((key & kMask) - kOffset)};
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
  bin_keys_.clear();
  bins_.clear();
}

void VotingSpace::Add(const Eigen::Vector3d& position, int vote) {
  entries_.emplace_back(PackKey(BinOf(position)), vote);
}

const std::vector<VotingSpace::Bin>& VotingSpace::Bins() {
  std::sort(entries_.begin(), entries_.end());
  sorted_votes_.clear();
  sorted_votes_.reserve(entries_.size());
  for (const auto& entry : entries_) sorted_votes_.push_back(entry.second);
  bins_.clear();
  bin_keys_.clear();
  for (size_t begin = 0; begin < entries_.size();) {
    size_t end = begin + 1;
    while (end < entries_.size() && entries_[end].first == entries_[begin].first) ++end;
    bin_keys_.push_back(entries_[begin].first);
    bins_.push_back({UnpackKey(entries_[begin].first),
                     std::span<const int>(sorted_votes_.data() + begin, end - begin)});
    begin = end;
  }
  return bins_;
}

int VotingSpace::Find(const Eigen::Vector3i& index) const {
  const int64_t key = PackKey(index);
  auto it = std::lower_bound(bin_keys_.begin(), bin_keys_.end(), key);
  return it != bin_keys_.end() && *it == key ? static_cast<int>(it - bin_keys_.begin()) : -1;
}

}  // namespace sightline::core
