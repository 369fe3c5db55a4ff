#pragma once
// The position accumulator of ISM voting (ism.md §4.2): a sparse 3-D grid of
// cubic bins; only positions are binned, orientations are verified later.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace sightline::core {

class VotingSpace {
 public:
  explicit VotingSpace(double bin_size) : inverse_bin_size_(1.0 / bin_size) {}

  // Bin i on an axis covers [(i - 1/2) b, (i + 1/2) b); values within 1e-6 b
  // below a boundary already count to the upper bin.
  Eigen::Vector3i BinOf(const Eigen::Vector3d& position) const;

  // Empties the space for a new bin size, keeping its memory for reuse.
  void Reset(double bin_size);

  void Add(const Eigen::Vector3d& position, int vote);

  struct Bin {
    Eigen::Vector3i index;
    std::span<const int> votes;  // in insertion order
  };

  // The non-empty bins in a fixed order (by index), so results never depend
  // on hashing. Call once, after all Add calls.
  const std::vector<Bin>& Bins();

  // Position of the bin with this index in Bins(), or -1 if it is empty.
  int Find(const Eigen::Vector3i& index) const;

  // The bitwise or of `masks` (one per bin of Bins(), in the same order)
  // over the bins at `index` and its 26 neighbours that hold votes.
  uint64_t OrAround(const Eigen::Vector3i& index, std::span<const uint64_t> masks) const;
  // The same for every bin of Bins(), in one sweep over the sorted bins
  // instead of 27 lookups each.
  std::vector<uint64_t> OrOverNeighbours(std::span<const uint64_t> masks) const;

 private:
  // Open addressing: the bins are found in time linear in the votes, and
  // only the distinct bins are sorted (recognition bins thousands of votes
  // per ISM, and looks up 27 neighbours of every bin).
  size_t SlotOf(int64_t key) const;
  static constexpr int64_t kEmpty = -1;  // packed keys are never negative

  double inverse_bin_size_;
  std::vector<std::pair<int64_t, int>> entries_;
  std::vector<int> sorted_votes_;
  int shift_ = 60;                   // 64 - log2(table size)
  std::vector<int64_t> table_keys_;  // kEmpty where free
  std::vector<int> table_bins_;      // bin per slot: first-seen order, then position in bins_
  std::vector<int64_t> keys_of_bins_;
  std::vector<int64_t> sorted_keys_;  // the key of each bin of bins_
  std::vector<int> counts_;
  std::vector<int> bin_of_entry_;
  std::vector<int> order_;  // first-seen bins by key
  std::vector<int> rank_;   // position in bins_ per first-seen bin
  std::vector<int> begin_;  // first vote per bin, and the end
  std::vector<int> next_;
  std::vector<Bin> bins_;
};

}  // namespace sightline::core
