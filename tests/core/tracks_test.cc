#include "core/tracks.h"

#include <gtest/gtest.h>

#include "tests/core/synthetic_scene.h"

namespace sightline::core {
namespace {

using testing::Jittered;
using testing::Object;

TEST(Thinned, KeepsAtMostTheGivenNumberEvenlySpaced) {
  const Tracks tracks =
      MakeTracks(Jittered({Object("Cup", {0, 0, 0}), Object("Plate", {0.3, 0, 0})}, 1000, 0.01));
  const Tracks thinned = Thinned(tracks, 100);
  EXPECT_EQ(thinned.snapshot_count, 100);
  ASSERT_EQ(thinned.objects, tracks.objects);
  for (int k = 0; k < 100; ++k) {
    EXPECT_TRUE(thinned.poses[1][k]->isApprox(*tracks.poses[1][k * 10])) << k;
  }
  EXPECT_EQ(Thinned(tracks, 0).snapshot_count, 1000);
  EXPECT_EQ(Thinned(tracks, 5000).snapshot_count, 1000);
}

TEST(Thinned, KeepsEveryPairSeenTogetherAndEveryObject) {
  // A fork seen only once, in a snapshot evenly spaced picks would leave out.
  std::vector<Snapshot> snapshots =
      Jittered({Object("Cup", {0, 0, 0}), Object("Plate", {0.3, 0, 0})}, 1000, 0.01);
  snapshots[501].objects.push_back(Object("Fork", {0.5, 0, 0}));
  const Tracks tracks = MakeTracks(snapshots);
  const Tracks thinned = Thinned(tracks, 10);
  ASSERT_EQ(thinned.objects, tracks.objects);
  EXPECT_EQ(thinned.snapshot_count, 11);
  const int fork = tracks.Find("Fork", "1");
  EXPECT_EQ(thinned.Seen(fork), 1);
  EXPECT_EQ(thinned.CoOccurrences(fork, tracks.Find("Cup", "1")), 1);
  EXPECT_EQ(thinned.CoOccurrences(fork, tracks.Find("Plate", "1")), 1);
}

}  // namespace
}  // namespace sightline::core
