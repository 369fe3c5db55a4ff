// The demonstrated places of the informed direct search (search.md §5.2).
#include "core/search/demonstrated_places.h"

#include <gtest/gtest.h>

namespace sightline::core {
namespace {

ObjectObservation At(const std::string& type, const std::string& id, double x) {
  ObjectObservation o{type, id, Eigen::Isometry3d::Identity(), 1.0};
  o.pose.translation() = Eigen::Vector3d(x, 0.0, 0.0);
  return o;
}

// Ten snapshots: a cup moving along x, a plate that stays, a knife seen once.
std::vector<Snapshot> Recording() {
  std::vector<Snapshot> snapshots;
  for (int i = 0; i < 10; ++i) {
    Snapshot s;
    s.objects = {At("Cup", "1", i * 0.1), At("Plate", "1", 5.0)};
    if (i == 3) s.objects.push_back(At("Knife", "", 7.0));
    snapshots.push_back(s);
  }
  return snapshots;
}

TEST(DemonstratedPlaces, OnePoseListPerObjectInRecordingOrder) {
  const std::vector<DemonstratedObject> objects = DemonstratedObjects(Recording());
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_EQ(objects[0].type, "Cup");
  EXPECT_EQ(objects[0].poses.size(), 10u);
  EXPECT_DOUBLE_EQ(objects[0].poses[4].translation().x(), 0.4);
  EXPECT_EQ(objects[2].type, "Knife");
  EXPECT_EQ(objects[2].poses.size(), 1u);
}

TEST(DemonstratedPlaces, BudgetSharedByTheMissingObjectsAtEvenSteps) {
  const std::vector<DemonstratedObject> objects = DemonstratedObjects(Recording());
  // The plate is found (by id), so the cup and the knife share 10 poses.
  const auto places = DemonstratedPlaces(objects, {At("Plate", "1", 5.2)}, 10);
  ASSERT_EQ(places.size(), 6u);  // 5 of the cup's 10, the knife's only one
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(places[k].type, "Cup");
    EXPECT_DOUBLE_EQ(places[k].T_world_object.translation().x(), 0.2 * k);  // every other
    EXPECT_EQ(places[k].instance, -1);
  }
  EXPECT_EQ(places[5].type, "Knife");
  // A found object without id stands for any of its type.
  EXPECT_TRUE(
      DemonstratedPlaces(objects, {At("Cup", "", 0), At("Plate", "", 0), At("Knife", "", 0)}, 10)
          .empty());
  // Another id of the type does not.
  EXPECT_EQ(DemonstratedPlaces(objects, {At("Cup", "2", 0)}, 30).size(), 10u + 10u + 1u);
  EXPECT_TRUE(DemonstratedPlaces(objects, {}, 0).empty());
}

}  // namespace
}  // namespace sightline::core
