#include "core/voting_space.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace sightline::core
