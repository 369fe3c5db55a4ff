#include "core/voting_space.h"

#include <gtest/gtest.h>

#include <random>

namespace sightline::core {
namespace {

// ism.md §12: bin i covers [(i-1/2)b, (i+1/2)b), and values within 1e-6 b
// below the upper boundary already count to the next bin.
TEST(VotingSpace, BinIndexRoundsHalfUpWithEpsilonSnapping) {
  const double b = 0.1;
  VotingSpace space(b);
  for (int i : {-3, 0, 4}) {
    EXPECT_EQ(space.BinOf({(i + 0.5) * b - 1e-4 * b, 0, 0}).x(), i);
    EXPECT_EQ(space.BinOf({(i + 0.5) * b - 1e-8 * b, 0, 0}).x(), i + 1);
    EXPECT_EQ(space.BinOf({(i + 0.5) * b, 0, 0}).x(), i + 1);
    EXPECT_EQ(space.BinOf({0, (i - 0.5) * b + 1e-4 * b, 0}).y(), i);
  }
}

TEST(VotingSpace, GroupsVotesPerBinInInsertionOrder) {
  VotingSpace space(1.0);
  space.Add({0.1, 0.0, 0.0}, 7);
  space.Add({5.0, 0.0, 0.0}, 8);
  space.Add({-0.2, 0.3, 0.1}, 9);
  const auto& bins = space.Bins();
  ASSERT_EQ(bins.size(), 2u);
  const int origin = space.Find({0, 0, 0});
  ASSERT_GE(origin, 0);
  EXPECT_EQ(std::vector<int>(bins[origin].votes.begin(), bins[origin].votes.end()),
            (std::vector<int>{7, 9}));
  EXPECT_EQ(space.Find({1, 0, 0}), -1);
  EXPECT_GE(space.Find({5, 0, 0}), 0);
}

TEST(VotingSpace, ResetForgetsTheVotesAndTakesTheNewBinSize) {
  VotingSpace space(1.0);
  space.Add({0.1, 0.0, 0.0}, 7);
  space.Add({5.0, 0.0, 0.0}, 8);
  ASSERT_EQ(space.Bins().size(), 2u);
  space.Reset(0.1);
  EXPECT_EQ(space.BinOf({0.26, 0.0, 0.0}), Eigen::Vector3i(3, 0, 0));
  space.Add({0.26, 0.0, 0.0}, 1);
  const auto& bins = space.Bins();
  ASSERT_EQ(bins.size(), 1u);
  EXPECT_EQ(bins[0].index, Eigen::Vector3i(3, 0, 0));
  EXPECT_EQ(std::vector<int>(bins[0].votes.begin(), bins[0].votes.end()), std::vector<int>{1});
  EXPECT_EQ(space.Find({0, 0, 0}), -1);
}

// The sweep over sorted keys must gather what 27 lookups per bin gather,
// also where bins lie at the edge of the packed key range (there it takes
// the lookups, as a neighbour's key is no longer the bin's plus an offset).
TEST(VotingSpace, OrOverNeighboursGathersWhatTheLookupsFind) {
  for (double far : {0.0, 1048575.0, -1048576.0}) {
    SCOPED_TRACE(far);
    VotingSpace space(1.0);
    std::mt19937 random(7);
    std::uniform_real_distribution<double> near(-3.0, 3.0);
    for (int v = 0; v < 300; ++v)
      space.Add({far + near(random), near(random), -far + near(random)}, v);
    const auto& bins = space.Bins();
    std::vector<uint64_t> masks;
    for (size_t b = 0; b < bins.size(); ++b)
      masks.push_back(uint64_t{1} << (b % 64) | uint64_t{1} << (b * 7 % 64));
    const std::vector<uint64_t> gathered = space.OrOverNeighbours(masks);
    ASSERT_EQ(gathered.size(), bins.size());
    int with_neighbours = 0;
    for (size_t b = 0; b < bins.size(); ++b) {
      uint64_t expected = 0;
      int found = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const int n = space.Find(bins[b].index + Eigen::Vector3i(dx, dy, dz));
            if (n >= 0) {
              expected |= masks[n];
              ++found;
            }
          }
      EXPECT_EQ(gathered[b], expected) << bins[b].index.transpose();
      EXPECT_EQ(space.OrAround(bins[b].index, masks), expected);
      with_neighbours += found > 1;
    }
    EXPECT_GT(with_neighbours, 0);
    // Around a place without votes, only its neighbours count.
    const Eigen::Vector3i beside = bins.front().index - Eigen::Vector3i(1, 0, 0);
    if (space.Find(beside) < 0) {
      EXPECT_NE(space.OrAround(beside, masks) & masks.front(), 0u);
    }
    EXPECT_EQ(space.OrAround(bins.front().index + Eigen::Vector3i(0, 50, 0), masks), 0u);
  }
}

}  // namespace
}  // namespace sightline::core
