// ModelStore contract: versioned scene models.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <numeric>
#include <thread>

#include "assertions.h"
#include "backends.h"
#include "storage/records.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Pair;
using ::testing::StartsWith;

class Models : public StoreTest {
 protected:
  v1::SceneModel Put(const v1::SceneModel& model) {
    StatusOr<v1::SceneModel> stored = store_->PutModel(kDefaultNamespace, model);
    EXPECT_TRUE(IsOk(stored));
    return stored.ok() ? *stored : v1::SceneModel();
  }

  std::vector<int64_t> Versions(const Page<v1::SceneModel>& page) {
    std::vector<int64_t> versions;
    for (const v1::SceneModel& model : page.items) versions.push_back(model.version());
    return versions;
  }
};

bool HasRelationPoses(const v1::SceneModel& model) {
  for (const v1::Ism& ism : model.isms()) {
    for (const v1::IsmMember& member : ism.members()) {
      if (member.relations_size() > 0) return true;
    }
  }
  return false;
}

TEST_P(Models, VersionsCountUpPerName) {
  EXPECT_EQ(Put(Model("breakfast", 1)).version(), 1);
  EXPECT_EQ(Put(Model("breakfast", 2)).version(), 2);
  EXPECT_EQ(Put(Model("dinner", 3)).version(), 1);
  EXPECT_EQ(Put(Model("breakfast", 4)).version(), 3);
}

TEST_P(Models, PutSetsVersionCreatedAtAndChecksumOverTheRest) {
  v1::SceneModel model = Model("breakfast", 1);
  model.set_version(99);  // ignored: the store assigns versions
  model.set_sha256("stale");
  const v1::SceneModel stored = Put(model);

  EXPECT_EQ(stored.version(), 1);
  EXPECT_GT(stored.created_at().seconds(), 1'600'000'000);
  EXPECT_THAT(stored.sha256(), MatchesRegex("[0-9a-f]{64}"));
  StatusOr<std::string> bytes = ModelChecksumBytes(stored);
  ASSERT_TRUE(IsOk(bytes));
  EXPECT_EQ(stored.sha256(), *Sha256Hex(*bytes));
  EXPECT_TRUE(HasRelationPoses(stored));  // the full view

  v1::SceneModel expected = Model("breakfast", 1);
  expected.set_version(1);
  expected.set_sha256(stored.sha256());
  *expected.mutable_created_at() = stored.created_at();
  expected.set_namespace_(std::string(kDefaultNamespace));
  EXPECT_TRUE(ProtoEqual(expected, stored));
}

TEST_P(Models, GetFullReturnsWhatPutStored) {
  const v1::SceneModel stored = Put(Model("breakfast", 1));
  StatusOr<v1::SceneModel> got = store_->GetModel(kDefaultNamespace, "breakfast", 1, true);
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(stored, *got));
}

TEST_P(Models, VersionZeroIsTheNewest) {
  Put(Model("breakfast", 1));
  const v1::SceneModel newest = Put(Model("breakfast", 2));
  Put(Model("dinner", 3));
  StatusOr<v1::SceneModel> got = store_->GetModel(kDefaultNamespace, "breakfast", 0, true);
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(newest, *got));

  StatusOr<v1::SceneModel> pinned = store_->GetModel(kDefaultNamespace, "breakfast", 1, true);
  ASSERT_TRUE(IsOk(pinned));
  EXPECT_EQ(pinned->summary().brief_report(), "seed 1");
}

TEST_P(Models, BasicViewClearsRelationPosesButKeepsCounts) {
  const v1::SceneModel stored = Put(Model("breakfast", 1, /*poses=*/3));
  StatusOr<v1::SceneModel> basic = store_->GetModel(kDefaultNamespace, "breakfast", 1, false);
  ASSERT_TRUE(IsOk(basic));
  EXPECT_FALSE(HasRelationPoses(*basic));
  EXPECT_EQ(basic->isms(1).members(0).relation_count(), 3);
  EXPECT_EQ(basic->sha256(), stored.sha256());  // the checksum of the stored (full) model

  v1::SceneModel expected = stored;
  ClearRelationPoses(expected);
  EXPECT_TRUE(ProtoEqual(expected, *basic));
}

TEST_P(Models, AbsentModelsAreNotFound) {
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 0, true), Code::kNotFound));
  Put(Model("breakfast", 1));
  StatusOr<v1::SceneModel> missing = store_->GetModel(kDefaultNamespace, "breakfast", 2, true);
  EXPECT_TRUE(HasCode(missing, Code::kNotFound));
  EXPECT_THAT(missing.status().message(), HasSubstr("version 2"));
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "dinner", 1, false), Code::kNotFound));
}

TEST_P(Models, NegativeVersionsAreInvalid) {
  Put(Model("breakfast", 1));
  EXPECT_TRUE(
      HasCode(store_->GetModel(kDefaultNamespace, "breakfast", -1, true), Code::kInvalidArgument));
  EXPECT_TRUE(
      HasCode(store_->DeleteModel(kDefaultNamespace, "breakfast", -1), Code::kInvalidArgument));
}

TEST_P(Models, ModelWithoutNameIsInvalid) {
  EXPECT_TRUE(HasCode(store_->PutModel(kDefaultNamespace, Model("", 1)), Code::kInvalidArgument));
}

TEST_P(Models, DeleteOneVersionKeepsTheOthers) {
  for (int seed = 1; seed <= 3; ++seed) Put(Model("breakfast", seed));
  StatusOr<int> deleted = store_->DeleteModel(kDefaultNamespace, "breakfast", 3);
  ASSERT_TRUE(IsOk(deleted));
  EXPECT_EQ(*deleted, 1);

  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 3, true), Code::kNotFound));
  EXPECT_TRUE(IsOk(store_->GetModel(kDefaultNamespace, "breakfast", 1, true)));
  StatusOr<v1::SceneModel> newest = store_->GetModel(kDefaultNamespace, "breakfast", 0, false);
  ASSERT_TRUE(IsOk(newest));
  EXPECT_EQ(newest->version(), 2);
  EXPECT_TRUE(HasCode(store_->DeleteModel(kDefaultNamespace, "breakfast", 3), Code::kNotFound));
}

TEST_P(Models, DeleteVersionZeroDeletesEveryVersion) {
  for (int seed = 1; seed <= 3; ++seed) Put(Model("breakfast", seed));
  Put(Model("dinner", 4));
  StatusOr<int> deleted = store_->DeleteModel(kDefaultNamespace, "breakfast", 0);
  ASSERT_TRUE(IsOk(deleted));
  EXPECT_EQ(*deleted, 3);

  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 0, true), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteModel(kDefaultNamespace, "breakfast", 0), Code::kNotFound));
  StatusOr<std::map<std::string, int64_t>> latest = store_->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_THAT(*latest, ElementsAre(Pair("dinner", 1)));
}

TEST_P(Models, DeletedNewestVersionNumberIsNeverReused) {
  for (int seed = 1; seed <= 3; ++seed) Put(Model("breakfast", seed));
  ASSERT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 3)));

  const v1::SceneModel next = Put(Model("breakfast", 4));
  EXPECT_EQ(next.version(), 4);
  // A client that pinned version 3 is told it is gone, never given seed 4.
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 3, true), Code::kNotFound));
  StatusOr<v1::SceneModel> newest = store_->GetModel(kDefaultNamespace, "breakfast", 0, true);
  ASSERT_TRUE(IsOk(newest));
  EXPECT_TRUE(ProtoEqual(next, *newest));
  StatusOr<Page<v1::SceneModel>> versions = store_->ListModels(kDefaultNamespace, "breakfast", {});
  ASSERT_TRUE(IsOk(versions));
  EXPECT_EQ(Versions(*versions), (std::vector<int64_t>{4, 2, 1}));
  StatusOr<std::map<std::string, int64_t>> latest = store_->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_THAT(*latest, ElementsAre(Pair("breakfast", 4)));

  // Deleting the newest again, and again, keeps counting up.
  ASSERT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 4)));
  ASSERT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 2)));
  EXPECT_EQ(Put(Model("breakfast", 5)).version(), 5);
}

TEST_P(Models, DeletingEveryVersionKeepsTheCount) {
  for (int seed = 1; seed <= 3; ++seed) Put(Model("breakfast", seed));
  Put(Model("dinner", 4));
  ASSERT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 0)));
  StatusOr<std::map<std::string, int64_t>> gone = store_->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(gone));
  EXPECT_THAT(*gone, ElementsAre(Pair("dinner", 1)));  // no versions, no entry

  EXPECT_EQ(Put(Model("breakfast", 5)).version(), 4);
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 1, true), Code::kNotFound));
  StatusOr<Page<v1::SceneModel>> versions = store_->ListModels(kDefaultNamespace, "breakfast", {});
  ASSERT_TRUE(IsOk(versions));
  EXPECT_EQ(Versions(*versions), (std::vector<int64_t>{4}));
  // Each name has its own count.
  EXPECT_EQ(Put(Model("dinner", 6)).version(), 2);
  EXPECT_EQ(Put(Model("lunch", 7)).version(), 1);
}

TEST_P(Models, FailedPutUsesUpNoVersion) {
  Put(Model("breakfast", 1));
  EXPECT_TRUE(HasCode(store_->PutModel(kDefaultNamespace, Model("", 2)), Code::kInvalidArgument));
  EXPECT_EQ(Put(Model("breakfast", 3)).version(), 2);
}

TEST_P(Models, ListWithoutNameGivesNewestOfEachByName) {
  Put(Model("dinner", 1));
  Put(Model("breakfast", 2));
  Put(Model("dinner", 3));
  Put(Model("lunch", 4));

  StatusOr<Page<v1::SceneModel>> page = store_->ListModels(kDefaultNamespace, "", {});
  ASSERT_TRUE(IsOk(page));
  ASSERT_EQ(page->items.size(), 3u);
  EXPECT_EQ(page->items[0].name(), "breakfast");
  EXPECT_EQ(page->items[1].name(), "dinner");
  EXPECT_EQ(page->items[1].version(), 2);
  EXPECT_EQ(page->items[2].name(), "lunch");
  EXPECT_EQ(page->next_page_token, "");
  for (const v1::SceneModel& model : page->items) EXPECT_FALSE(HasRelationPoses(model));
}

TEST_P(Models, ListWithNameGivesEveryVersionNewestFirst) {
  for (int seed = 1; seed <= 3; ++seed) Put(Model("breakfast", seed));
  Put(Model("dinner", 4));
  StatusOr<Page<v1::SceneModel>> page = store_->ListModels(kDefaultNamespace, "breakfast", {});
  ASSERT_TRUE(IsOk(page));
  EXPECT_EQ(Versions(*page), (std::vector<int64_t>{3, 2, 1}));
  for (const v1::SceneModel& model : page->items) EXPECT_FALSE(HasRelationPoses(model));

  StatusOr<Page<v1::SceneModel>> none = store_->ListModels(kDefaultNamespace, "lunch", {});
  ASSERT_TRUE(IsOk(none));
  EXPECT_TRUE(none->items.empty());
}

TEST_P(Models, PagesOfThreeWalkSevenNames) {
  std::vector<std::string> names;
  for (int i = 0; i < 7; ++i) {
    names.push_back("scene_" + std::to_string(i));
    Put(Model(names.back(), i));
  }
  std::vector<std::string> listed;
  std::vector<size_t> page_sizes;
  PageRequest request{.page_size = 3};
  do {
    StatusOr<Page<v1::SceneModel>> page = store_->ListModels(kDefaultNamespace, "", request);
    ASSERT_TRUE(IsOk(page));
    page_sizes.push_back(page->items.size());
    for (const v1::SceneModel& model : page->items) listed.push_back(model.name());
    request.page_token = page->next_page_token;
  } while (!request.page_token.empty() && page_sizes.size() < 10);
  EXPECT_EQ(page_sizes, (std::vector<size_t>{3, 3, 1}));
  EXPECT_EQ(listed, names);
}

TEST_P(Models, PagesOfThreeWalkSevenVersions) {
  for (int seed = 1; seed <= 7; ++seed) Put(Model("breakfast", seed));
  std::vector<std::vector<int64_t>> pages;
  PageRequest request{.page_size = 3};
  do {
    StatusOr<Page<v1::SceneModel>> page =
        store_->ListModels(kDefaultNamespace, "breakfast", request);
    ASSERT_TRUE(IsOk(page));
    pages.push_back(Versions(*page));
    request.page_token = page->next_page_token;
  } while (!request.page_token.empty() && pages.size() < 10);
  EXPECT_EQ(pages, (std::vector<std::vector<int64_t>>{{7, 6, 5}, {4, 3, 2}, {1}}));
}

TEST_P(Models, MalformedOrForeignPageTokenIsInvalidArgument) {
  Put(Model("breakfast", 1));
  Put(Model("breakfast", 2));
  StatusOr<Page<v1::SceneModel>> versions =
      store_->ListModels(kDefaultNamespace, "breakfast", {.page_size = 1});
  ASSERT_TRUE(IsOk(versions));
  ASSERT_NE(versions->next_page_token, "");

  // A token of the version listing does not page the name listing.
  StatusOr<Page<v1::SceneModel>> names =
      store_->ListModels(kDefaultNamespace, "", {.page_token = versions->next_page_token});
  EXPECT_TRUE(HasCode(names, Code::kInvalidArgument));
  StatusOr<Page<v1::SceneModel>> garbage =
      store_->ListModels(kDefaultNamespace, "breakfast", {.page_token = "%%"});
  EXPECT_TRUE(HasCode(garbage, Code::kInvalidArgument));
  EXPECT_THAT(garbage.status().message(), StartsWith("page_token: "));
}

TEST_P(Models, LatestVersionsNamesEveryModel) {
  StatusOr<std::map<std::string, int64_t>> empty = store_->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(empty));
  EXPECT_TRUE(empty->empty());

  Put(Model("breakfast", 1));
  Put(Model("breakfast", 2));
  Put(Model("dinner", 3));
  StatusOr<std::map<std::string, int64_t>> latest = store_->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_THAT(*latest, ElementsAre(Pair("breakfast", 2), Pair("dinner", 1)));
}

TEST_P(Models, CorruptedBytesAreDataLossNamingModelAndVersion) {
  Put(Model("breakfast", 1));
  Put(Model("breakfast", 2));
  GetParam().corrupt_model(url_, "breakfast", 2);

  for (bool full : {true, false}) {
    StatusOr<v1::SceneModel> got = store_->GetModel(kDefaultNamespace, "breakfast", 2, full);
    EXPECT_TRUE(HasCode(got, Code::kDataLoss));
    EXPECT_THAT(got.status().message(), HasSubstr("'breakfast'"));
    EXPECT_THAT(got.status().message(), HasSubstr("version 2"));
  }
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 0, true), Code::kDataLoss));
  // Listings name the damaged version instead of failing, so one bad row
  // does not hide the others.
  for (const std::string name : {"breakfast", ""}) {
    StatusOr<Page<v1::SceneModel>> listed = store_->ListModels(kDefaultNamespace, name, {});
    ASSERT_TRUE(IsOk(listed));
    ASSERT_FALSE(listed->items.empty());
    const v1::SceneModel& newest = listed->items.front();
    EXPECT_EQ(newest.name(), "breakfast");
    EXPECT_EQ(newest.version(), 2);
    EXPECT_THAT(newest.damage(), HasSubstr("version 2"));
    EXPECT_TRUE(newest.objects().empty());
    EXPECT_TRUE(newest.has_created_at());
  }
  StatusOr<Page<v1::SceneModel>> versions = store_->ListModels(kDefaultNamespace, "breakfast", {});
  ASSERT_TRUE(IsOk(versions));
  ASSERT_EQ(versions->items.size(), 2u);
  EXPECT_TRUE(versions->items[1].damage().empty());
  // Other versions are untouched, and the damaged one can still be deleted.
  EXPECT_TRUE(IsOk(store_->GetModel(kDefaultNamespace, "breakfast", 1, true)));
  EXPECT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 2)));
  EXPECT_TRUE(IsOk(store_->GetModel(kDefaultNamespace, "breakfast", 0, true)));
}

// Writers on separate threads must get versions 1..N, each exactly once.
void ExpectGaplessVersions(std::vector<ModelStore*> stores, int threads_per_store,
                           int puts_per_thread) {
  std::mutex mu;
  std::vector<int64_t> versions;
  std::vector<std::thread> threads;
  for (ModelStore* store : stores) {
    for (int t = 0; t < threads_per_store; ++t) {
      threads.emplace_back([&, store, t] {
        for (int i = 0; i < puts_per_thread; ++i) {
          StatusOr<v1::SceneModel> stored =
              store->PutModel(kDefaultNamespace, Model("breakfast", t * 100 + i));
          std::lock_guard lock(mu);
          EXPECT_TRUE(IsOk(stored));
          if (stored.ok()) versions.push_back(stored->version());
        }
      });
    }
  }
  for (std::thread& thread : threads) thread.join();

  const int total = static_cast<int>(stores.size()) * threads_per_store * puts_per_thread;
  std::vector<int64_t> expected(total);
  std::iota(expected.begin(), expected.end(), 1);
  std::sort(versions.begin(), versions.end());
  EXPECT_EQ(versions, expected);

  StatusOr<std::map<std::string, int64_t>> latest =
      stores[0]->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_THAT(*latest, ElementsAre(Pair("breakfast", total)));
}

TEST_P(Models, ConcurrentPutsOnOneStoreGetDistinctGaplessVersions) {
  ExpectGaplessVersions({store_.get()}, 4, 10);
}

TEST_P(Models, ConcurrentPutsThroughTwoHandlesGetDistinctGaplessVersions) {
  std::unique_ptr<ModelStore> other = OpenAgain();
  ASSERT_NE(other, nullptr);
  ExpectGaplessVersions({store_.get(), other.get()}, 2, 10);
}

INSTANTIATE_TEST_SUITE_P(Backends, Models, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
