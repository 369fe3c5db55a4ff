// ModelStore contract: versioned environments (occupancy maps).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

class Environments : public StoreTest {
 protected:
  v1::Environment Put(const v1::Environment& environment) {
    StatusOr<v1::Environment> stored = store_->PutEnvironment(kDefaultNamespace, environment);
    EXPECT_TRUE(IsOk(stored));
    return stored.ok() ? *stored : v1::Environment();
  }

  // The version of `name` that GetEnvironment(name, 0) finds, or 0 (and a
  // failure) if none.
  int64_t Newest(const std::string& name) {
    StatusOr<v1::Environment> newest = store_->GetEnvironment(kDefaultNamespace, name, 0, false);
    EXPECT_TRUE(IsOk(newest));
    return newest.ok() ? newest->version() : 0;
  }
};

v1::OccupancyMap WithoutCells(v1::OccupancyMap map) {
  map.clear_cells();
  return map;
}

TEST_P(Environments, VersionsCountUpPerName) {
  EXPECT_EQ(Put(Environment("lab", 1)).version(), 1);
  EXPECT_EQ(Put(Environment("lab", 2)).version(), 2);
  EXPECT_EQ(Put(Environment("kitchen", 3)).version(), 1);
  EXPECT_EQ(Put(Environment("lab", 4)).version(), 3);
}

// Older versions go, but not one an active session was started on; once
// that session ends, it goes too. Other names and namespaces are untouched.
TEST_P(Environments, PruneKeepsTheNewestAndThoseOfActiveSessions) {
  for (int i = 1; i <= 4; ++i) Put(Environment("lab", i));
  Put(Environment("kitchen", 9));
  ASSERT_TRUE(IsOk(store_->PutEnvironment("team-b", Environment("lab", 5))));
  v1::SearchSession session = Search(1);
  session.set_state(v1::SEARCH_ACTIVE);
  session.set_environment("lab");
  session.set_environment_version(1);
  StatusOr<v1::SearchSession> active = store_->CreateSearch(kDefaultNamespace, session);
  ASSERT_TRUE(IsOk(active));

  StatusOr<int> pruned = store_->PruneEnvironment(kDefaultNamespace, "lab", 2);
  ASSERT_TRUE(IsOk(pruned));
  EXPECT_EQ(*pruned, 1) << "version 2: 3 and 4 are the newest, 1 is the session's";
  const auto versions = [&] {
    std::vector<int64_t> found;
    for (int64_t v = 1; v <= 4; ++v)
      if (store_->GetEnvironment(kDefaultNamespace, "lab", v, false).ok()) found.push_back(v);
    return found;
  };
  EXPECT_EQ(versions(), (std::vector<int64_t>{1, 3, 4}));

  v1::SearchSession ended = *active;
  ended.set_state(v1::SEARCH_ENDED);
  ASSERT_TRUE(IsOk(store_->UpdateSearch(kDefaultNamespace, ended)));
  pruned = store_->PruneEnvironment(kDefaultNamespace, "lab", 2);
  ASSERT_TRUE(IsOk(pruned));
  EXPECT_EQ(*pruned, 1);
  EXPECT_EQ(versions(), (std::vector<int64_t>{3, 4}));
  EXPECT_EQ(Newest("kitchen"), 1);
  EXPECT_TRUE(IsOk(store_->GetEnvironment("team-b", "lab", 1, false)));
  EXPECT_TRUE(
      HasCode(store_->PruneEnvironment(kDefaultNamespace, "lab", 0), Code::kInvalidArgument));
}

TEST_P(Environments, PutSetsVersionCreatedAtAndChecksumAndClearsCells) {
  v1::Environment environment = Environment("lab", 1);
  environment.set_version(99);  // ignored: the store assigns versions
  environment.set_sha256("stale");
  const v1::Environment stored = Put(environment);

  EXPECT_EQ(stored.version(), 1);
  EXPECT_GT(stored.created_at().seconds(), 1'600'000'000);
  EXPECT_THAT(stored.sha256(), MatchesRegex("[0-9a-f]{64}"));
  StatusOr<std::string> bytes = DeterministicBytes(Environment("lab", 1).map());
  ASSERT_TRUE(IsOk(bytes));
  EXPECT_EQ(stored.sha256(), *Sha256Hex(*bytes));  // of the map with its cells

  // Width, height, resolution and origin stay; only the cells go.
  v1::Environment expected;
  expected.set_name("lab");
  expected.set_version(1);
  *expected.mutable_map() = WithoutCells(Environment("lab", 1).map());
  *expected.mutable_created_at() = stored.created_at();
  expected.set_sha256(stored.sha256());
  expected.set_namespace_(std::string(kDefaultNamespace));
  EXPECT_TRUE(ProtoEqual(expected, stored));
}

TEST_P(Environments, GetWithCellsReturnsTheWholeMap) {
  const v1::Environment stored = Put(Environment("lab", 1));
  StatusOr<v1::Environment> got = store_->GetEnvironment(kDefaultNamespace, "lab", 1, true);
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(Environment("lab", 1).map(), got->map()));
  EXPECT_EQ(got->map().cells().size(), 24u);

  v1::Environment expected = stored;
  *expected.mutable_map() = Environment("lab", 1).map();
  EXPECT_TRUE(ProtoEqual(expected, *got));
}

TEST_P(Environments, GetWithoutCellsReturnsWhatPutReturned) {
  const v1::Environment stored = Put(Environment("lab", 1));
  StatusOr<v1::Environment> got = store_->GetEnvironment(kDefaultNamespace, "lab", 1, false);
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(stored, *got));
  EXPECT_TRUE(got->map().cells().empty());
}

TEST_P(Environments, VersionZeroIsTheNewest) {
  Put(Environment("lab", 1));
  Put(Environment("lab", 2));
  Put(Environment("kitchen", 3));
  StatusOr<v1::Environment> newest = store_->GetEnvironment(kDefaultNamespace, "lab", 0, true);
  ASSERT_TRUE(IsOk(newest));
  EXPECT_EQ(newest->version(), 2);
  EXPECT_TRUE(ProtoEqual(Environment("lab", 2).map(), newest->map()));

  StatusOr<v1::Environment> pinned = store_->GetEnvironment(kDefaultNamespace, "lab", 1, true);
  ASSERT_TRUE(IsOk(pinned));
  EXPECT_TRUE(ProtoEqual(Environment("lab", 1).map(), pinned->map()));
}

TEST_P(Environments, AbsentEnvironmentsAreNotFound) {
  EXPECT_TRUE(HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", 0, true), Code::kNotFound));
  Put(Environment("lab", 1));
  StatusOr<v1::Environment> missing = store_->GetEnvironment(kDefaultNamespace, "lab", 2, false);
  EXPECT_TRUE(HasCode(missing, Code::kNotFound));
  EXPECT_THAT(missing.status().message(), HasSubstr("'lab' version 2"));
  EXPECT_TRUE(
      HasCode(store_->GetEnvironment(kDefaultNamespace, "kitchen", 1, true), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteEnvironment(kDefaultNamespace, "kitchen", 0), Code::kNotFound));
}

TEST_P(Environments, NegativeVersionsAndEmptyNamesAreInvalid) {
  Put(Environment("lab", 1));
  EXPECT_TRUE(
      HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", -1, true), Code::kInvalidArgument));
  EXPECT_TRUE(
      HasCode(store_->DeleteEnvironment(kDefaultNamespace, "lab", -1), Code::kInvalidArgument));
  StatusOr<v1::Environment> unnamed = store_->PutEnvironment(kDefaultNamespace, Environment("", 2));
  EXPECT_TRUE(HasCode(unnamed, Code::kInvalidArgument));
  EXPECT_THAT(unnamed.status().message(), HasSubstr("environment.name"));
  // Nothing was deleted or written by the refused calls.
  EXPECT_EQ(Newest("lab"), 1);
  EXPECT_EQ(Put(Environment("lab", 3)).version(), 2);
}

TEST_P(Environments, DeleteOneVersionKeepsTheOthers) {
  for (int seed = 1; seed <= 3; ++seed) Put(Environment("lab", seed));
  StatusOr<int> deleted = store_->DeleteEnvironment(kDefaultNamespace, "lab", 3);
  ASSERT_TRUE(IsOk(deleted));
  EXPECT_EQ(*deleted, 1);

  EXPECT_TRUE(HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", 3, true), Code::kNotFound));
  EXPECT_TRUE(IsOk(store_->GetEnvironment(kDefaultNamespace, "lab", 1, true)));
  EXPECT_EQ(Newest("lab"), 2);
  EXPECT_TRUE(HasCode(store_->DeleteEnvironment(kDefaultNamespace, "lab", 3), Code::kNotFound));
}

TEST_P(Environments, DeleteVersionZeroDeletesEveryVersionOfThatName) {
  for (int seed = 1; seed <= 3; ++seed) Put(Environment("lab", seed));
  Put(Environment("kitchen", 4));
  StatusOr<int> deleted = store_->DeleteEnvironment(kDefaultNamespace, "lab", 0);
  ASSERT_TRUE(IsOk(deleted));
  EXPECT_EQ(*deleted, 3);

  EXPECT_TRUE(HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", 0, true), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteEnvironment(kDefaultNamespace, "lab", 0), Code::kNotFound));
  EXPECT_EQ(Newest("kitchen"), 1);
}

TEST_P(Environments, DeletedVersionNumbersAreNeverReused) {
  for (int seed = 1; seed <= 3; ++seed) Put(Environment("lab", seed));
  ASSERT_TRUE(IsOk(store_->DeleteEnvironment(kDefaultNamespace, "lab", 3)));
  EXPECT_EQ(Put(Environment("lab", 4)).version(), 4);
  // A robot that pinned version 3 is told it is gone, never given seed 4's map.
  EXPECT_TRUE(HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", 3, true), Code::kNotFound));

  ASSERT_TRUE(IsOk(store_->DeleteEnvironment(kDefaultNamespace, "lab", 0)));
  EXPECT_EQ(Put(Environment("lab", 5)).version(), 5);
  EXPECT_TRUE(HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", 1, true), Code::kNotFound));
  // Each name has its own count.
  EXPECT_EQ(Put(Environment("kitchen", 6)).version(), 1);
}

TEST_P(Environments, NumbersAreSeparateFromModels) {
  Put(Environment("breakfast", 1));
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", 1))));
  StatusOr<v1::SceneModel> model = store_->PutModel(kDefaultNamespace, Model("breakfast", 2));
  ASSERT_TRUE(IsOk(model));
  EXPECT_EQ(model->version(), 2);
  EXPECT_EQ(Put(Environment("breakfast", 2)).version(), 2);
}

TEST_P(Environments, ListGivesNewestOfEachByNameWithoutCells) {
  Put(Environment("lab", 1));
  Put(Environment("kitchen", 2));
  const v1::Environment lab = Put(Environment("lab", 3));
  Put(Environment("office", 4));

  StatusOr<Page<v1::Environment>> page = store_->ListEnvironments(kDefaultNamespace, {});
  ASSERT_TRUE(IsOk(page));
  ASSERT_EQ(page->items.size(), 3u);
  EXPECT_EQ(page->items[0].name(), "kitchen");
  EXPECT_TRUE(ProtoEqual(lab, page->items[1]));
  EXPECT_EQ(page->items[2].name(), "office");
  EXPECT_EQ(page->next_page_token, "");
  for (const v1::Environment& environment : page->items) {
    EXPECT_TRUE(environment.map().cells().empty());
    EXPECT_EQ(environment.map().width(), 6);
  }
}

TEST_P(Environments, EmptyStoreListsNothing) {
  StatusOr<Page<v1::Environment>> page = store_->ListEnvironments(kDefaultNamespace, {});
  ASSERT_TRUE(IsOk(page));
  EXPECT_TRUE(page->items.empty());
  EXPECT_EQ(page->next_page_token, "");
}

TEST_P(Environments, PagesOfThreeWalkSevenNames) {
  std::vector<std::string> names;
  for (int i = 0; i < 7; ++i) {
    names.push_back("room_" + std::to_string(i));
    Put(Environment(names.back(), i + 1));
    Put(Environment(names.back(), i + 2));  // two versions, listed once
  }
  std::vector<std::string> listed;
  std::vector<size_t> page_sizes;
  PageRequest request{.page_size = 3};
  do {
    StatusOr<Page<v1::Environment>> page = store_->ListEnvironments(kDefaultNamespace, request);
    ASSERT_TRUE(IsOk(page));
    page_sizes.push_back(page->items.size());
    for (const v1::Environment& environment : page->items) {
      listed.push_back(environment.name());
      EXPECT_EQ(environment.version(), 2);
    }
    request.page_token = page->next_page_token;
  } while (!request.page_token.empty() && page_sizes.size() < 10);
  EXPECT_EQ(page_sizes, (std::vector<size_t>{3, 3, 1}));
  EXPECT_EQ(listed, names);
}

TEST_P(Environments, MalformedOrForeignPageTokenIsInvalidArgument) {
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", 1))));
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("dinner", 2))));
  StatusOr<Page<v1::SceneModel>> models =
      store_->ListModels(kDefaultNamespace, "", {.page_size = 1});
  ASSERT_TRUE(IsOk(models));
  ASSERT_NE(models->next_page_token, "");

  // A token of the model listing does not page environments.
  StatusOr<Page<v1::Environment>> foreign =
      store_->ListEnvironments(kDefaultNamespace, {.page_token = models->next_page_token});
  EXPECT_TRUE(HasCode(foreign, Code::kInvalidArgument));
  StatusOr<Page<v1::Environment>> garbage =
      store_->ListEnvironments(kDefaultNamespace, {.page_token = "%%"});
  EXPECT_TRUE(HasCode(garbage, Code::kInvalidArgument));
  EXPECT_THAT(garbage.status().message(), StartsWith("page_token: "));
}

TEST_P(Environments, CorruptedMapIsDataLossWhenItsCellsAreRead) {
  Put(Environment("lab", 1));
  Put(Environment("lab", 2));
  GetParam().corrupt_environment(url_, "lab", 2);

  StatusOr<v1::Environment> got = store_->GetEnvironment(kDefaultNamespace, "lab", 2, true);
  EXPECT_TRUE(HasCode(got, Code::kDataLoss));
  EXPECT_THAT(got.status().message(), HasSubstr("'lab' version 2"));
  EXPECT_TRUE(HasCode(store_->GetEnvironment(kDefaultNamespace, "lab", 0, true), Code::kDataLoss));
  // Metadata reads do not touch the cells; other versions are untouched, and
  // the damaged one can still be deleted.
  EXPECT_TRUE(IsOk(store_->GetEnvironment(kDefaultNamespace, "lab", 2, false)));
  EXPECT_TRUE(IsOk(store_->ListEnvironments(kDefaultNamespace, {})));
  EXPECT_TRUE(IsOk(store_->GetEnvironment(kDefaultNamespace, "lab", 1, true)));
  EXPECT_TRUE(IsOk(store_->DeleteEnvironment(kDefaultNamespace, "lab", 2)));
  EXPECT_TRUE(IsOk(store_->GetEnvironment(kDefaultNamespace, "lab", 0, true)));
}

INSTANTIATE_TEST_SUITE_P(Backends, Environments, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
