#include "core/relation_topology.h"

#include <gtest/gtest.h>

namespace sightline::core {
namespace {

TEST(RelationTopology, NormalizesSortsAndDeduplicatesPairs) {
  const RelationTopology t(3, {{2, 0}, {1, 2}, {0, 2}});
  EXPECT_EQ(t.relations(), (std::vector<Relation>{{0, 2}, {1, 2}}));
  EXPECT_TRUE(t.Contains(2, 1));
  EXPECT_FALSE(t.Contains(0, 1));
  EXPECT_EQ(t.Degree(2), 2);
}

TEST(RelationTopology, StarAndCompleteUseTheRelationIndexOrder) {
  EXPECT_EQ(RelationTopology::Complete(3).relations(),
            (std::vector<Relation>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(RelationTopology::Star(4, 2).relations(),
            (std::vector<Relation>{{0, 2}, {1, 2}, {2, 3}}));
}

TEST(RelationTopology, ConnectivityNeedsEveryObjectReachable) {
  EXPECT_TRUE(RelationTopology(1, {}).IsConnected());
  EXPECT_FALSE(RelationTopology(3, {{0, 1}}).IsConnected());
  EXPECT_TRUE(RelationTopology(3, {{0, 1}, {1, 2}}).IsConnected());
  EXPECT_FALSE(RelationTopology(4, {{0, 1}, {2, 3}}).IsConnected());
}

TEST(RelationTopology, ValidityRejectsSelfRelationsAndUnknownObjects) {
  EXPECT_FALSE(RelationTopology(2, {{1, 1}}).IsValid());
  EXPECT_FALSE(RelationTopology(2, {{0, 2}}).IsValid());
  EXPECT_TRUE(RelationTopology(2, {{0, 1}}).IsValid());
}

}  // namespace
}  // namespace sightline::core
