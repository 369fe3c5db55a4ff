// ModelStore contract: demonstrations.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "assertions.h"
#include "backends.h"
#include "storage/records.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::StartsWith;

class Demonstrations : public StoreTest {
 protected:
  v1::Demonstration Put(const v1::Demonstration& demo) {
    StatusOr<v1::Demonstration> stored = store_->PutDemonstration(kDefaultNamespace, demo);
    EXPECT_TRUE(IsOk(stored));
    return stored.ok() ? *stored : v1::Demonstration();
  }
};

TEST_P(Demonstrations, PutReturnsMetadataWithoutSnapshots) {
  const v1::Demonstration demo = Demo("breakfast", 3, 1);
  const v1::Demonstration stored = Put(demo);

  EXPECT_THAT(stored.id(), MatchesRegex("demo-[0-9a-f]{16}"));
  EXPECT_EQ(stored.category(), "breakfast");
  EXPECT_EQ(stored.source(), demo.source());
  EXPECT_EQ(stored.snapshot_count(), 3);
  EXPECT_EQ(stored.object_count(), 3);  // Cup/1, Plate/1, Cup/2
  ASSERT_EQ(stored.object_types_size(), 1);
  EXPECT_TRUE(ProtoEqual(demo.object_types(0), stored.object_types(0)));
  EXPECT_THAT(stored.sha256(), MatchesRegex("[0-9a-f]{64}"));
  EXPECT_GT(stored.created_at().seconds(), 1'600'000'000);
  EXPECT_EQ(stored.snapshots_size(), 0);
}

TEST_P(Demonstrations, ChecksumIsSha256OfTheSerializedSnapshots) {
  const v1::Demonstration demo = Demo("breakfast", 2, 1);
  v1::SnapshotBatch batch;
  *batch.mutable_snapshots() = demo.snapshots();
  StatusOr<std::string> bytes = DeterministicBytes(batch);
  ASSERT_TRUE(IsOk(bytes));
  EXPECT_EQ(Put(demo).sha256(), *Sha256Hex(*bytes));
}

TEST_P(Demonstrations, GetReturnsWhatPutStored) {
  const v1::Demonstration demo = Demo("breakfast", 4, 2);
  const v1::Demonstration stored = Put(demo);

  StatusOr<v1::Demonstration> metadata =
      store_->GetDemonstration(kDefaultNamespace, stored.id(), false);
  ASSERT_TRUE(IsOk(metadata));
  EXPECT_TRUE(ProtoEqual(stored, *metadata));

  StatusOr<v1::Demonstration> full = store_->GetDemonstration(kDefaultNamespace, stored.id(), true);
  ASSERT_TRUE(IsOk(full));
  EXPECT_TRUE(ProtoEqual(stored, WithoutSnapshots(*full)));
  v1::Demonstration expected_snapshots;
  *expected_snapshots.mutable_snapshots() = demo.snapshots();
  v1::Demonstration actual_snapshots;
  *actual_snapshots.mutable_snapshots() = full->snapshots();
  EXPECT_TRUE(ProtoEqual(expected_snapshots, actual_snapshots));
}

TEST_P(Demonstrations, EmptyDemonstrationRoundTrips) {
  v1::Demonstration demo;
  demo.set_category("empty");
  const v1::Demonstration stored = Put(demo);
  EXPECT_EQ(stored.snapshot_count(), 0);
  EXPECT_EQ(stored.object_count(), 0);

  StatusOr<v1::Demonstration> full = store_->GetDemonstration(kDefaultNamespace, stored.id(), true);
  ASSERT_TRUE(IsOk(full));
  EXPECT_TRUE(ProtoEqual(stored, *full));
}

TEST_P(Demonstrations, SameSnapshotsGiveSameChecksumOthersDiffer) {
  const v1::Demonstration a = Put(Demo("breakfast", 2, 1));
  const v1::Demonstration b = Put(Demo("breakfast", 2, 1));
  const v1::Demonstration c = Put(Demo("breakfast", 2, 2));
  EXPECT_NE(a.id(), b.id());
  EXPECT_EQ(a.sha256(), b.sha256());
  EXPECT_NE(a.sha256(), c.sha256());
}

TEST_P(Demonstrations, RetryWithSameKeyAndContentReturnsTheStoredOne) {
  const v1::Demonstration first = Put(Demo("breakfast", 3, 1, "upload-7"));
  const v1::Demonstration retry = Put(Demo("breakfast", 3, 1, "upload-7"));
  EXPECT_TRUE(ProtoEqual(first, retry));  // same id, same created_at

  StatusOr<Page<v1::Demonstration>> all = store_->ListDemonstrations(kDefaultNamespace, "", {});
  ASSERT_TRUE(IsOk(all));
  EXPECT_EQ(all->items.size(), 1u);
}

TEST_P(Demonstrations, SameKeyWithOtherContentIsAlreadyExists) {
  const v1::Demonstration first = Put(Demo("breakfast", 3, 1, "upload-7"));
  StatusOr<v1::Demonstration> other =
      store_->PutDemonstration(kDefaultNamespace, Demo("breakfast", 3, 2, "upload-7"));
  EXPECT_TRUE(HasCode(other, Code::kAlreadyExists));
  EXPECT_THAT(other.status().message(), HasSubstr("upload-7"));

  StatusOr<Page<v1::Demonstration>> all = store_->ListDemonstrations(kDefaultNamespace, "", {});
  ASSERT_TRUE(IsOk(all));
  ASSERT_EQ(all->items.size(), 1u);
  EXPECT_EQ(all->items[0].id(), first.id());
}

// The same key and snapshots, but one other field of the upload changed:
// not a retry, whichever field it is.
struct OtherUpload {
  std::string field;  // as named in the ALREADY_EXISTS message
  std::function<void(v1::Demonstration&)> change;
};

std::vector<OtherUpload> OtherUploads() {
  return {
      {"category", [](v1::Demonstration& demo) { demo.set_category("dinner"); }},
      {"source", [](v1::Demonstration& demo) { demo.set_source("another robot"); }},
      {"source", [](v1::Demonstration& demo) { demo.clear_source(); }},
      {"object_types",
       [](v1::Demonstration& demo) {
         demo.mutable_object_types(0)->set_symmetry(v1::SYMMETRY_NONE);
       }},
      {"object_types",
       [](v1::Demonstration& demo) { demo.mutable_object_types(0)->mutable_axis()->set_z(1.0); }},
      {"object_types", [](v1::Demonstration& demo) { demo.add_object_types()->set_type("Plate"); }},
      {"object_types", [](v1::Demonstration& demo) { demo.clear_object_types(); }},
      {"object_types",
       [](v1::Demonstration& demo) {  // the same types in another order
         demo.add_object_types()->set_type("Plate");
         demo.mutable_object_types()->SwapElements(0, 1);
       }},
      {"snapshots",
       [](v1::Demonstration& demo) {
         demo.mutable_snapshots(1)->mutable_objects(0)->set_confidence(0.5);
       }},
      {"snapshots", [](v1::Demonstration& demo) { demo.mutable_snapshots()->RemoveLast(); }},
  };
}

TEST_P(Demonstrations, SameKeyWithAnyOtherFieldIsAlreadyExistsNamingIt) {
  v1::Demonstration original = Demo("breakfast", 3, 1, "upload-7");
  original.add_object_types()->set_type("Fork");  // two types, so a reorder is visible
  const v1::Demonstration first = Put(original);

  for (const OtherUpload& other : OtherUploads()) {
    v1::Demonstration changed = original;
    other.change(changed);
    StatusOr<v1::Demonstration> result = store_->PutDemonstration(kDefaultNamespace, changed);
    EXPECT_TRUE(HasCode(result, Code::kAlreadyExists)) << other.field;
    EXPECT_THAT(result.status().message(), HasSubstr("upload-7")) << other.field;
    EXPECT_THAT(result.status().message(), HasSubstr(first.id())) << other.field;
    EXPECT_THAT(result.status().message(), HasSubstr("differs in " + other.field + ")"))
        << other.field;
  }

  // Nothing was written, and the original upload still counts as a retry.
  StatusOr<Page<v1::Demonstration>> all = store_->ListDemonstrations(kDefaultNamespace, "", {});
  ASSERT_TRUE(IsOk(all));
  ASSERT_EQ(all->items.size(), 1u);
  EXPECT_TRUE(ProtoEqual(first, all->items[0]));
  EXPECT_TRUE(ProtoEqual(first, Put(original)));
}

TEST_P(Demonstrations, SameKeyWithSeveralOtherFieldsNamesEveryOne) {
  const v1::Demonstration first = Put(Demo("breakfast", 3, 1, "upload-7"));
  v1::Demonstration changed = Demo("dinner", 3, 1, "upload-7");
  changed.clear_object_types();
  StatusOr<v1::Demonstration> result = store_->PutDemonstration(kDefaultNamespace, changed);
  EXPECT_TRUE(HasCode(result, Code::kAlreadyExists));
  EXPECT_THAT(result.status().message(), HasSubstr("differs in category, object_types)"));
  // The key alone ties uploads together: under a new key it is a new demonstration.
  changed.set_idempotency_key("upload-8");
  EXPECT_NE(Put(changed).id(), first.id());
}

TEST_P(Demonstrations, RetryIgnoresWhatTheStoreAssigns) {
  const v1::Demonstration first = Put(Demo("breakfast", 2, 1, "upload-7"));
  v1::Demonstration retry = Demo("breakfast", 2, 1, "upload-7");
  retry.set_id("demo-ffffffffffffffff");  // ignored on input, as for a new upload
  retry.set_sha256("stale");
  retry.set_snapshot_count(99);
  retry.set_object_count(99);
  EXPECT_TRUE(ProtoEqual(first, Put(retry)));
}

TEST_P(Demonstrations, UploadsWithoutKeyAreNeverMerged) {
  const v1::Demonstration a = Put(Demo("breakfast", 1, 1));
  const v1::Demonstration b = Put(Demo("breakfast", 1, 1));
  EXPECT_NE(a.id(), b.id());
  EXPECT_EQ(b.idempotency_key(), "");
}

TEST_P(Demonstrations, UnknownIdIsNotFound) {
  EXPECT_TRUE(HasCode(store_->GetDemonstration(kDefaultNamespace, "demo-0000000000000000", false),
                      Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->GetDemonstration(kDefaultNamespace, "demo-0000000000000000", true),
                      Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteDemonstration(kDefaultNamespace, "demo-0000000000000000"),
                      Code::kNotFound));
}

TEST_P(Demonstrations, DeleteRemovesOnlyThatDemonstration) {
  const v1::Demonstration keep = Put(Demo("breakfast", 1, 1));
  const v1::Demonstration drop = Put(Demo("breakfast", 1, 2));
  ASSERT_TRUE(IsOk(store_->DeleteDemonstration(kDefaultNamespace, drop.id())));

  EXPECT_TRUE(
      HasCode(store_->GetDemonstration(kDefaultNamespace, drop.id(), false), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteDemonstration(kDefaultNamespace, drop.id()), Code::kNotFound));
  EXPECT_TRUE(IsOk(store_->GetDemonstration(kDefaultNamespace, keep.id(), false)));
}

TEST_P(Demonstrations, ListIsOldestFirstAndFiltersByCategory) {
  const v1::Demonstration a = Put(Demo("breakfast", 1, 1));
  const v1::Demonstration b = Put(Demo("dinner", 1, 2));
  const v1::Demonstration c = Put(Demo("breakfast", 1, 3));

  StatusOr<Page<v1::Demonstration>> all = store_->ListDemonstrations(kDefaultNamespace, "", {});
  ASSERT_TRUE(IsOk(all));
  ASSERT_EQ(all->items.size(), 3u);
  EXPECT_EQ(all->items[0].id(), a.id());
  EXPECT_EQ(all->items[1].id(), b.id());
  EXPECT_EQ(all->items[2].id(), c.id());
  EXPECT_EQ(all->next_page_token, "");
  for (const v1::Demonstration& demo : all->items) EXPECT_EQ(demo.snapshots_size(), 0);

  StatusOr<Page<v1::Demonstration>> breakfast =
      store_->ListDemonstrations(kDefaultNamespace, "breakfast", {});
  ASSERT_TRUE(IsOk(breakfast));
  ASSERT_EQ(breakfast->items.size(), 2u);
  EXPECT_TRUE(ProtoEqual(a, breakfast->items[0]));
  EXPECT_TRUE(ProtoEqual(c, breakfast->items[1]));

  StatusOr<Page<v1::Demonstration>> none =
      store_->ListDemonstrations(kDefaultNamespace, "lunch", {});
  ASSERT_TRUE(IsOk(none));
  EXPECT_TRUE(none->items.empty());
}

TEST_P(Demonstrations, PagesOfThreeWalkSevenInOrder) {
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) ids.push_back(Put(Demo("breakfast", 1, i)).id());

  std::vector<std::string> listed;
  std::vector<size_t> page_sizes;
  PageRequest request{.page_size = 3};
  do {
    StatusOr<Page<v1::Demonstration>> page =
        store_->ListDemonstrations(kDefaultNamespace, "breakfast", request);
    ASSERT_TRUE(IsOk(page));
    page_sizes.push_back(page->items.size());
    for (const v1::Demonstration& demo : page->items) listed.push_back(demo.id());
    request.page_token = page->next_page_token;
  } while (!request.page_token.empty() && page_sizes.size() < 10);

  EXPECT_EQ(page_sizes, (std::vector<size_t>{3, 3, 1}));
  EXPECT_EQ(listed, ids);
}

TEST_P(Demonstrations, ExactlyFullLastPageHasNoToken) {
  for (int i = 0; i < 6; ++i) Put(Demo("breakfast", 1, i));
  StatusOr<Page<v1::Demonstration>> first =
      store_->ListDemonstrations(kDefaultNamespace, "", {.page_size = 3});
  ASSERT_TRUE(IsOk(first));
  ASSERT_NE(first->next_page_token, "");
  StatusOr<Page<v1::Demonstration>> second = store_->ListDemonstrations(
      kDefaultNamespace, "", {.page_size = 3, .page_token = first->next_page_token});
  ASSERT_TRUE(IsOk(second));
  EXPECT_EQ(second->items.size(), 3u);
  EXPECT_EQ(second->next_page_token, "");
}

TEST_P(Demonstrations, PageSizeDefaultsToFifty) {
  for (int i = 0; i < 51; ++i) Put(Demo("breakfast", 0, i));
  StatusOr<Page<v1::Demonstration>> page =
      store_->ListDemonstrations(kDefaultNamespace, "", {.page_size = 0});
  ASSERT_TRUE(IsOk(page));
  EXPECT_EQ(page->items.size(), 50u);
  EXPECT_NE(page->next_page_token, "");
}

TEST_P(Demonstrations, MalformedPageTokenIsInvalidArgument) {
  Put(Demo("breakfast", 1, 1));
  for (const char* token : {"not a token", "abc", "zz", "6a6f62733a31"}) {  // last: "jobs:1"
    StatusOr<Page<v1::Demonstration>> page =
        store_->ListDemonstrations(kDefaultNamespace, "", {.page_size = 3, .page_token = token});
    EXPECT_TRUE(HasCode(page, Code::kInvalidArgument)) << token;
    EXPECT_THAT(page.status().message(), StartsWith("page_token: ")) << token;
  }
}

TEST_P(Demonstrations, LoadCategoryReturnsSnapshotsOldestFirst) {
  const v1::Demonstration a = Put(Demo("breakfast", 2, 1));
  Put(Demo("dinner", 5, 2));
  const v1::Demonstration c = Put(Demo("breakfast", 3, 3));

  StatusOr<std::vector<v1::Demonstration>> loaded =
      store_->LoadCategory(kDefaultNamespace, "breakfast");
  ASSERT_TRUE(IsOk(loaded));
  ASSERT_EQ(loaded->size(), 2u);
  EXPECT_EQ((*loaded)[0].id(), a.id());
  EXPECT_EQ((*loaded)[0].snapshots_size(), 2);
  EXPECT_EQ((*loaded)[1].id(), c.id());
  EXPECT_EQ((*loaded)[1].snapshots_size(), 3);
  EXPECT_TRUE(ProtoEqual(Demo("breakfast", 3, 3).snapshots(2), (*loaded)[1].snapshots(2)));

  StatusOr<std::vector<v1::Demonstration>> none = store_->LoadCategory(kDefaultNamespace, "lunch");
  ASSERT_TRUE(IsOk(none));
  EXPECT_TRUE(none->empty());
}

TEST_P(Demonstrations, CorruptedSnapshotsAreDataLoss) {
  const v1::Demonstration stored = Put(Demo("breakfast", 3, 1));
  GetParam().corrupt_snapshots(url_, stored.id());

  StatusOr<v1::Demonstration> full = store_->GetDemonstration(kDefaultNamespace, stored.id(), true);
  EXPECT_TRUE(HasCode(full, Code::kDataLoss));
  EXPECT_THAT(full.status().message(), HasSubstr(stored.id()));
  EXPECT_TRUE(HasCode(store_->LoadCategory(kDefaultNamespace, "breakfast"), Code::kDataLoss));
  // The metadata alone is still readable, so the damaged upload can be found and deleted.
  EXPECT_TRUE(IsOk(store_->GetDemonstration(kDefaultNamespace, stored.id(), false)));
}

INSTANTIATE_TEST_SUITE_P(Backends, Demonstrations, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
