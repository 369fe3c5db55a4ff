// The backend-independent record rules: ids, checksums, counts, views.

#include "storage/records.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <string>
#include <vector>

#include "assertions.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using ::testing::MatchesRegex;

TEST(Records, Sha256HexMatchesTheStandardVectors) {
  EXPECT_EQ(*Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(*Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Records, NewIdsArePrefixedRandomHex) {
  std::set<std::string> ids;
  for (int i = 0; i < 100; ++i) {
    StatusOr<std::string> id = NewId("job-");
    ASSERT_TRUE(IsOk(id));
    EXPECT_THAT(*id, MatchesRegex("job-[0-9a-f]{16}"));
    ids.insert(*id);
  }
  EXPECT_EQ(ids.size(), 100u);
}

TEST(Records, NewIdTakesTheRandomBytesAskedFor) {
  StatusOr<std::string> id = NewId("search-", 16);
  ASSERT_TRUE(IsOk(id));
  EXPECT_THAT(*id, MatchesRegex("search-[0-9a-f]{32}"));
}

TEST(Records, TimesConvertToMicrosAndBack) {
  constexpr int64_t kMicros = 1'700'000'000'123'456;
  const std::chrono::system_clock::time_point time{std::chrono::microseconds(kMicros)};
  EXPECT_EQ(ToMicros(time), kMicros);
  EXPECT_EQ(TimestampToMicros(MicrosToTimestamp(kMicros)), kMicros);
  EXPECT_EQ(MicrosToTimestamp(kMicros).nanos(), 123'456'000);
}

TEST(Records, NamesAreRequiredAndVersionsNotNegative) {
  EXPECT_TRUE(IsOk(CheckName("environment.name", "lab")));
  const Status unnamed = CheckName("environment.name", "");
  EXPECT_TRUE(HasCode(unnamed, Code::kInvalidArgument));
  EXPECT_EQ(unnamed.message(), "environment.name: required");
  EXPECT_TRUE(IsOk(CheckVersion(0)));
  EXPECT_TRUE(IsOk(CheckVersion(3)));
  EXPECT_TRUE(HasCode(CheckVersion(-1), Code::kInvalidArgument));
}

TEST(Records, EqualMessagesSerializeToEqualBytes) {
  StatusOr<std::string> a = DeterministicBytes(Model("breakfast", 1));
  StatusOr<std::string> b = DeterministicBytes(Model("breakfast", 1));
  StatusOr<std::string> c = DeterministicBytes(Model("breakfast", 2));
  ASSERT_TRUE(IsOk(a));
  EXPECT_EQ(*a, *b);
  EXPECT_NE(*a, *c);
}

TEST(Records, ObjectCountIsDistinctTypeAndId) {
  EXPECT_EQ(CountObjects(Demo("breakfast", 1, 1)), 2);  // Cup/1, Plate/1
  EXPECT_EQ(CountObjects(Demo("breakfast", 4, 1)), 3);  // + Cup/2
  EXPECT_EQ(CountObjects(v1::Demonstration()), 0);
}

TEST(Records, ObjectTypesBytesHoldOnlyTheObjectTypes) {
  const v1::Demonstration demo = Demo("breakfast", 2, 1);
  StatusOr<std::string> bytes = ObjectTypesBytes(demo);
  ASSERT_TRUE(IsOk(bytes));
  v1::Demonstration parsed;
  ASSERT_TRUE(parsed.ParseFromString(*bytes));
  v1::Demonstration expected;
  *expected.mutable_object_types() = demo.object_types();
  EXPECT_TRUE(ProtoEqual(expected, parsed));
}

// `demo` as the store holds it: metadata and the snapshots' sha256.
v1::Demonstration AsStored(const v1::Demonstration& demo) {
  v1::SnapshotBatch batch;
  *batch.mutable_snapshots() = demo.snapshots();
  v1::Demonstration stored = WithoutSnapshots(demo);
  stored.set_sha256(*Sha256Hex(*DeterministicBytes(batch)));
  return stored;
}

TEST(Records, IdempotencyCoversCategorySourceObjectTypesAndSnapshots) {
  const v1::Demonstration stored = AsStored(Demo("breakfast", 3, 1, "k"));
  using Conflicts = std::vector<std::string>;
  EXPECT_EQ(*IdempotencyConflicts(stored, AsStored(Demo("breakfast", 3, 1, "k"))), Conflicts{});

  v1::Demonstration upload = AsStored(Demo("breakfast", 3, 1, "k"));
  upload.set_id("demo-0123456789abcdef");  // assigned by the store: not compared
  upload.set_snapshot_count(7);
  upload.set_object_count(7);
  upload.mutable_created_at()->set_seconds(1);
  EXPECT_EQ(*IdempotencyConflicts(stored, upload), Conflicts{});

  upload.set_category("dinner");
  EXPECT_EQ(*IdempotencyConflicts(stored, upload), Conflicts{"category"});
  upload.set_source("elsewhere");
  EXPECT_EQ(*IdempotencyConflicts(stored, upload), (Conflicts{"category", "source"}));
  upload.mutable_object_types(0)->set_symmetry(v1::SYMMETRY_SPHERICAL);
  EXPECT_EQ(*IdempotencyConflicts(stored, upload),
            (Conflicts{"category", "source", "object_types"}));
  upload.set_sha256(AsStored(Demo("breakfast", 3, 2)).sha256());
  EXPECT_EQ(*IdempotencyConflicts(stored, upload),
            (Conflicts{"category", "source", "object_types", "snapshots"}));

  v1::Demonstration only_snapshots = AsStored(Demo("breakfast", 4, 1, "k"));
  EXPECT_EQ(*IdempotencyConflicts(stored, only_snapshots), Conflicts{"snapshots"});
}

TEST(Records, ModelChecksumIgnoresShaAndCreatedAtOnly) {
  v1::SceneModel model = Model("breakfast", 1);
  StatusOr<std::string> plain = ModelChecksumBytes(model);
  model.set_sha256("anything");
  model.mutable_created_at()->set_seconds(123);
  StatusOr<std::string> stamped = ModelChecksumBytes(model);
  ASSERT_TRUE(IsOk(plain));
  EXPECT_EQ(*plain, *stamped);
  model.set_version(2);
  EXPECT_NE(*ModelChecksumBytes(model), *plain);
}

TEST(Records, ClearRelationPosesKeepsEverythingElse) {
  v1::SceneModel model = Model("breakfast", 1, 4);
  ClearRelationPoses(model);
  for (const v1::Ism& ism : model.isms()) {
    for (const v1::IsmMember& member : ism.members()) {
      EXPECT_EQ(member.relations_size(), 0);
      EXPECT_EQ(member.relation_count(), 4);
    }
  }
  EXPECT_EQ(model.objects_size(), 3);
}

TEST(Records, MicrosBecomeTimestamps) {
  const google::protobuf::Timestamp t = MicrosToTimestamp(1'700'000'000'123'456);
  EXPECT_EQ(t.seconds(), 1'700'000'000);
  EXPECT_EQ(t.nanos(), 123'456'000);
  EXPECT_GT(NowMicros(), 1'600'000'000'000'000);
}

}  // namespace
}  // namespace sightline::storage::testing
