#include "core/ism_tree_builder.h"

#include <gtest/gtest.h>

#include "core/learner.h"
#include "tests/core/synthetic_scene.h"

namespace sightline::core {
namespace {

using testing::Jittered;
using testing::Object;

std::vector<Snapshot> Triangle() {
  return Jittered({Object("A", {0, 0, 0}), Object("B", {0.3, 0, 0}), Object("C", {0, 0.3, 0})}, 5,
                  0.005);
}

LearnOptions Complete() {
  LearnOptions options;
  options.strategy = TopologyStrategy::kComplete;
  return options;
}

// ism.md §12: the complete topology on {A, B, C} is root A over {A, sub(B:
// B, C), C}, with 4 and 2 leaf slots.
TEST(IsmTreeBuilder, CompleteTriangleNestsOneSubScene) {
  const LearnResult r = Learn("tri", Triangle(), Complete());
  ASSERT_TRUE(r.ok());
  const SceneModel& m = r.model();
  ASSERT_EQ(m.isms.size(), 2u);
  EXPECT_EQ(m.objects[m.isms[0].reference_object].type, "A");
  EXPECT_EQ(m.isms[0].leaf_count, 4);
  EXPECT_EQ(m.isms[1].leaf_count, 2);
  EXPECT_EQ(m.isms[1].parent, 0);
  EXPECT_EQ(m.objects[m.isms[1].reference_object].type, "B");
  ASSERT_EQ(m.isms[0].members.size(), 3u);
  EXPECT_FALSE(m.isms[0].members[0].is_sub_scene());  // A itself
  EXPECT_EQ(m.isms[0].members[1].sub_ism, 1);         // B's sub-scene
  EXPECT_FALSE(m.isms[0].members[2].is_sub_scene());  // C as a leaf
  EXPECT_EQ(m.TreeHeight(), 2);
  // One relation pose per snapshot and member.
  for (const Ism& ism : m.isms) {
    for (const IsmMember& member : ism.members) EXPECT_EQ(member.relations.size(), 5u);
  }
}

TEST(IsmTreeBuilder, StarIsOneIsmWithEveryObjectAsLeaf) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kStar;
  const LearnResult r = Learn("tri", Triangle(), options);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.model().isms.size(), 1u);
  EXPECT_EQ(r.model().isms[0].leaf_count, 3);
  EXPECT_EQ(r.summary.relation_count, 2);
}

TEST(IsmTreeBuilder, SelfRelationOfAPlainReferenceIsIdentity) {
  const LearnResult r = Learn("tri", Triangle(), Complete());
  const IsmMember& self = r.model().isms[0].members[0];
  for (const auto& relation : self.relations)
    EXPECT_TRUE(relation.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(IsmTreeBuilder, RelationsSkipSnapshotsWhereAPartnerIsMissing) {
  auto snapshots = Triangle();
  snapshots[2].objects.pop_back();  // C unseen once
  const LearnResult r = Learn("tri", snapshots, Complete());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.model().isms[0].members[2].relations.size(), 4u);
}

TEST(Learner, RejectsTooFewSnapshotsAndObjectsAndBadExplicitTopologies) {
  EXPECT_EQ(Learn("x", {Triangle()[0]}, {}).error().field, "snapshots");
  EXPECT_EQ(Learn("x", Jittered({Object("A", {0, 0, 0})}, 3, 0.01), {}).error().field, "snapshots");
  LearnOptions options;
  options.strategy = TopologyStrategy::kExplicit;
  options.relations = {{{"A", "1"}, {"B", "1"}}};
  EXPECT_EQ(Learn("x", Triangle(), options).error().field, "relations");  // C not connected
  options.relations = {{{"A", "1"}, {"Z", "1"}}};
  EXPECT_EQ(Learn("x", Triangle(), options).error().field, "relations[0].b");
  options.relations = {{{"A", "1"}, {"B", "1"}}, {{"B", "1"}, {"C", "1"}}};
  const LearnResult path = Learn("x", Triangle(), options);
  ASSERT_TRUE(path.ok());
  EXPECT_EQ(path.summary.relation_count, 2);
}

}  // namespace
}  // namespace sightline::core
