// ModelStore contract: what is written survives closing and reopening.

#include <gtest/gtest.h>

#include "assertions.h"
#include "backends.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using Persistence = StoreTest;

TEST_P(Persistence, ReopenedStoreHasEverythingAndContinuesVersions) {
  StatusOr<v1::Demonstration> demo =
      store_->PutDemonstration(kDefaultNamespace, Demo("breakfast", 2, 1, "k1"));
  StatusOr<v1::SceneModel> model = store_->PutModel(kDefaultNamespace, Model("breakfast", 1));
  StatusOr<v1::Job> job = store_->CreateJob(kDefaultNamespace, LearnJob("breakfast"));
  ASSERT_TRUE(IsOk(demo));
  ASSERT_TRUE(IsOk(model));
  ASSERT_TRUE(IsOk(job));
  store_.reset();

  store_ = OpenAgain();
  ASSERT_NE(store_, nullptr);
  StatusOr<v1::Demonstration> demo_again =
      store_->GetDemonstration(kDefaultNamespace, demo->id(), false);
  ASSERT_TRUE(IsOk(demo_again));
  EXPECT_TRUE(ProtoEqual(*demo, *demo_again));
  StatusOr<v1::SceneModel> model_again = store_->GetModel(kDefaultNamespace, "breakfast", 1, true);
  ASSERT_TRUE(IsOk(model_again));
  EXPECT_TRUE(ProtoEqual(*model, *model_again));
  StatusOr<v1::Job> job_again = store_->GetJob(kDefaultNamespace, job->id());
  ASSERT_TRUE(IsOk(job_again));
  EXPECT_TRUE(ProtoEqual(*job, *job_again));

  // Unique keys and version counters carry over too.
  EXPECT_TRUE(HasCode(store_->PutDemonstration(kDefaultNamespace, Demo("breakfast", 2, 9, "k1")),
                      Code::kAlreadyExists));
  StatusOr<v1::SceneModel> next = store_->PutModel(kDefaultNamespace, Model("breakfast", 2));
  ASSERT_TRUE(IsOk(next));
  EXPECT_EQ(next->version(), 2);
}

TEST_P(Persistence, DeletedVersionNumbersStayUsedAcrossReopenAndHandles) {
  for (int seed = 1; seed <= 3; ++seed)
    ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", seed))));
  ASSERT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 0)));
  store_.reset();

  store_ = OpenAgain();
  ASSERT_NE(store_, nullptr);
  std::unique_ptr<ModelStore> other = OpenAgain();
  ASSERT_NE(other, nullptr);
  StatusOr<v1::SceneModel> next = store_->PutModel(kDefaultNamespace, Model("breakfast", 4));
  ASSERT_TRUE(IsOk(next));
  EXPECT_EQ(next->version(), 4);
  ASSERT_TRUE(IsOk(other->DeleteModel(kDefaultNamespace, "breakfast", 4)));
  StatusOr<v1::SceneModel> after = other->PutModel(kDefaultNamespace, Model("breakfast", 5));
  ASSERT_TRUE(IsOk(after));
  EXPECT_EQ(after->version(), 5);
}

TEST_P(Persistence, EnvironmentsAndSearchesSurviveReopenAndCountersCarryOver) {
  StatusOr<v1::Environment> environment =
      store_->PutEnvironment(kDefaultNamespace, Environment("lab", 1));
  ASSERT_TRUE(IsOk(environment));
  ASSERT_TRUE(IsOk(store_->PutEnvironment(kDefaultNamespace, Environment("lab", 2))));
  ASSERT_TRUE(IsOk(store_->DeleteEnvironment(kDefaultNamespace, "lab", 2)));
  StatusOr<v1::SearchSession> session = store_->CreateSearch(kDefaultNamespace, Search(1));
  ASSERT_TRUE(IsOk(session));
  store_.reset();

  store_ = OpenAgain();
  ASSERT_NE(store_, nullptr);
  StatusOr<v1::Environment> environment_again =
      store_->GetEnvironment(kDefaultNamespace, "lab", 1, false);
  ASSERT_TRUE(IsOk(environment_again));
  EXPECT_TRUE(ProtoEqual(*environment, *environment_again));
  StatusOr<v1::SearchSession> session_again = store_->GetSearch(kDefaultNamespace, session->id());
  ASSERT_TRUE(IsOk(session_again));
  EXPECT_TRUE(ProtoEqual(*session, *session_again));

  StatusOr<v1::Environment> next = store_->PutEnvironment(kDefaultNamespace, Environment("lab", 3));
  ASSERT_TRUE(IsOk(next));
  EXPECT_EQ(next->version(), 3);
  StatusOr<v1::SearchSession> updated = store_->UpdateSearch(kDefaultNamespace, *session_again);
  ASSERT_TRUE(IsOk(updated));
  EXPECT_EQ(updated->revision(), 2);
}

TEST_P(Persistence, WritesThroughOneHandleAreSeenByAnother) {
  std::unique_ptr<ModelStore> other = OpenAgain();
  ASSERT_NE(other, nullptr);
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", 1))));
  StatusOr<std::map<std::string, int64_t>> latest = other->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_EQ(latest->count("breakfast"), 1u);

  ASSERT_TRUE(IsOk(other->CreateJob(kDefaultNamespace, LearnJob("breakfast"))));
  StatusOr<std::optional<v1::Job>> claimed = store_->ClaimJob("w1", std::chrono::seconds(60));
  ASSERT_TRUE(IsOk(claimed));
  EXPECT_TRUE(claimed->has_value());
  StatusOr<std::optional<v1::Job>> again = other->ClaimJob("w2", std::chrono::seconds(60));
  ASSERT_TRUE(IsOk(again));
  EXPECT_FALSE(again->has_value());
}

INSTANTIATE_TEST_SUITE_P(Backends, Persistence, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
