#include "clients/sightline/upload.h"

#include <gtest/gtest.h>

#include "clients/sightline/session.h"

namespace sightline::cli {
namespace {

v1::ObjectObservation Object(const std::string& type, const std::string& id, double x) {
  v1::ObjectObservation object;
  object.set_type(type);
  object.set_id(id);
  object.mutable_pose()->mutable_position()->set_x(x);
  object.mutable_pose()->mutable_orientation()->set_w(1);
  return object;
}

formats::DemonstrationUpload Scene(const std::string& category, int snapshots) {
  formats::DemonstrationUpload scene;
  scene.header.set_category(category);
  for (int i = 0; i < snapshots; ++i) {
    v1::Snapshot snapshot;
    *snapshot.add_objects() = Object("Cup", "1", 0.1 * i);
    *snapshot.add_objects() = Object("Plate", "1", 0.2 * i);
    scene.snapshots.push_back(snapshot);
  }
  return scene;
}

TEST(IdempotencyKey, IsTheHexSha256OfCategoryAndSnapshots) {
  const std::string key = DefaultIdempotencyKey(Scene("breakfast", 3));
  EXPECT_EQ(key.size(), 64u);
  EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos);
  // Pinned: a CLI that computed another key for the same file would upload
  // it a second time instead of being a no-op.
  EXPECT_EQ(key, "45438871c1d92b7112115cce5a83cd85e676feb8d4bee5e1ca8bb7de31188d43");
}

TEST(IdempotencyKey, IsDeterministicAndIgnoresHeaderExtras) {
  formats::DemonstrationUpload a = Scene("breakfast", 5);
  formats::DemonstrationUpload b = Scene("breakfast", 5);
  b.header.set_source("another recording tool");
  v1::ObjectType cup;
  cup.set_type("Cup");
  cup.set_symmetry(v1::SYMMETRY_AXIAL);
  *b.header.add_object_types() = cup;
  EXPECT_EQ(DefaultIdempotencyKey(a), DefaultIdempotencyKey(a));
  EXPECT_EQ(DefaultIdempotencyKey(a), DefaultIdempotencyKey(b));
}

TEST(IdempotencyKey, ChangesWithCategoryOrSnapshots) {
  const std::string key = DefaultIdempotencyKey(Scene("breakfast", 5));
  EXPECT_NE(key, DefaultIdempotencyKey(Scene("breakfast2", 5)));
  EXPECT_NE(key, DefaultIdempotencyKey(Scene("breakfast", 4)));
  formats::DemonstrationUpload moved = Scene("breakfast", 5);
  moved.snapshots[2].mutable_objects(0)->mutable_pose()->mutable_position()->set_z(1e-9);
  EXPECT_NE(key, DefaultIdempotencyKey(moved));
  formats::DemonstrationUpload reordered = Scene("breakfast", 5);
  std::swap(reordered.snapshots[0], reordered.snapshots[1]);
  EXPECT_NE(key, DefaultIdempotencyKey(reordered));
}

TEST(IdempotencyKey, AssignKeepsFileKeysAndHonoursAnOverride) {
  std::vector<formats::DemonstrationUpload> scenes = {Scene("a", 2), Scene("b", 2)};
  scenes[1].header.set_idempotency_key("from-the-file");
  AssignIdempotencyKeys("", &scenes);
  EXPECT_EQ(scenes[0].header.idempotency_key(), DefaultIdempotencyKey(scenes[0]));
  EXPECT_EQ(scenes[1].header.idempotency_key(), "from-the-file");

  std::vector<formats::DemonstrationUpload> one = {Scene("a", 2)};
  AssignIdempotencyKeys("mine", &one);
  EXPECT_EQ(one[0].header.idempotency_key(), "mine");

  try {
    AssignIdempotencyKeys("mine", &scenes);
    FAIL() << "one key for two demonstrations";
  } catch (const CommandError& e) {
    EXPECT_EQ(e.exit_code(), kExitUsage);
  }
}

TEST(ObjectDatabase, AddsOnlyOccurringTypesTheFileDoesNotList) {
  formats::DemonstrationUpload scene = Scene("breakfast", 2);
  v1::ObjectType cup_from_file;
  cup_from_file.set_type("Cup");
  cup_from_file.set_symmetry(v1::SYMMETRY_NONE);
  *scene.header.add_object_types() = cup_from_file;

  std::vector<v1::ObjectType> database(3);
  database[0].set_type("Cup");
  database[0].set_symmetry(v1::SYMMETRY_AXIAL);
  database[1].set_type("Plate");
  database[1].set_symmetry(v1::SYMMETRY_AXIAL);
  database[2].set_type("Ball");
  database[2].set_symmetry(v1::SYMMETRY_SPHERICAL);
  AddObjectTypesFromDatabase(database, &scene);

  ASSERT_EQ(scene.header.object_types_size(), 2);
  EXPECT_EQ(scene.header.object_types(0).type(), "Cup");
  EXPECT_EQ(scene.header.object_types(0).symmetry(), v1::SYMMETRY_NONE);  // the file wins
  EXPECT_EQ(scene.header.object_types(1).type(), "Plate");
  EXPECT_EQ(scene.header.object_types(1).symmetry(), v1::SYMMETRY_AXIAL);
}

TEST(UploadMessages, HeaderThenBatchesOfAtMost64) {
  formats::DemonstrationUpload scene = Scene("breakfast", 130);
  scene.header.set_idempotency_key("k");
  const auto messages = UploadMessages(scene);
  ASSERT_EQ(messages.size(), 4u);
  ASSERT_TRUE(messages[0].has_header());
  EXPECT_EQ(messages[0].header().category(), "breakfast");
  EXPECT_EQ(messages[0].header().idempotency_key(), "k");
  EXPECT_EQ(messages[1].batch().snapshots_size(), 64);
  EXPECT_EQ(messages[2].batch().snapshots_size(), 64);
  EXPECT_EQ(messages[3].batch().snapshots_size(), 2);
  EXPECT_EQ(messages[3].batch().snapshots(1).objects(0).pose().position().x(), 0.1 * 129);

  EXPECT_EQ(UploadMessages(Scene("breakfast", 64)).size(), 2u);
  EXPECT_EQ(UploadMessages(Scene("breakfast", 0)).size(), 1u);
}

}  // namespace
}  // namespace sightline::cli
