// ModelStore contract: namespaces. Two teams share one store; each sees only
// its own records, and the other's are absent, not forbidden.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <optional>
#include <vector>

#include "assertions.h"
#include "backends.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using std::chrono::seconds;
using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::Pair;

constexpr std::string_view kTeamA = "team-a";
constexpr std::string_view kTeamB = "team-b";

class Namespaces : public StoreTest {
 protected:
  std::vector<std::string> ModelNames(std::string_view space) {
    StatusOr<Page<v1::SceneModel>> page = store_->ListModels(space, "", {});
    EXPECT_TRUE(IsOk(page));
    std::vector<std::string> names;
    if (page.ok()) {
      for (const v1::SceneModel& model : page->items) names.push_back(model.name());
    }
    return names;
  }
};

TEST_P(Namespaces, NamesAndVersionsAreCountedPerNamespace) {
  StatusOr<v1::SceneModel> a1 = store_->PutModel(kTeamA, Model("kitchen", 1));
  StatusOr<v1::SceneModel> a2 = store_->PutModel(kTeamA, Model("kitchen", 2));
  StatusOr<v1::SceneModel> b1 = store_->PutModel(kTeamB, Model("kitchen", 3));
  ASSERT_TRUE(IsOk(a1));
  ASSERT_TRUE(IsOk(a2));
  ASSERT_TRUE(IsOk(b1));
  EXPECT_EQ(a2->version(), 2);
  EXPECT_EQ(b1->version(), 1);  // team B's first kitchen, whatever team A has
  EXPECT_EQ(a1->namespace_(), kTeamA);
  EXPECT_EQ(b1->namespace_(), kTeamB);

  StatusOr<v1::SceneModel> newest_b = store_->GetModel(kTeamB, "kitchen", 0, true);
  ASSERT_TRUE(IsOk(newest_b));
  EXPECT_TRUE(ProtoEqual(*newest_b, *b1));
  EXPECT_TRUE(HasCode(store_->GetModel(kTeamB, "kitchen", 2, false), Code::kNotFound));

  StatusOr<std::map<std::string, int64_t>> latest_a = store_->LatestModelVersions(kTeamA);
  ASSERT_TRUE(IsOk(latest_a));
  EXPECT_THAT(*latest_a, ElementsAre(Pair("kitchen", 2)));

  // Deleting team B's model leaves team A's, and B's numbers stay used up.
  ASSERT_TRUE(IsOk(store_->DeleteModel(kTeamB, "kitchen", 0)));
  EXPECT_TRUE(IsOk(store_->GetModel(kTeamA, "kitchen", 1, false)));
  StatusOr<v1::SceneModel> b2 = store_->PutModel(kTeamB, Model("kitchen", 4));
  ASSERT_TRUE(IsOk(b2));
  EXPECT_EQ(b2->version(), 2);
}

TEST_P(Namespaces, AnotherNamespacesModelIsAbsent) {
  ASSERT_TRUE(IsOk(store_->PutModel(kTeamA, Model("kitchen", 1))));
  ASSERT_TRUE(IsOk(store_->PutModel(kTeamA, Model("office", 2))));
  EXPECT_TRUE(HasCode(store_->GetModel(kTeamB, "kitchen", 0, false), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->GetModel(kTeamB, "kitchen", 1, true), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteModel(kTeamB, "kitchen", 0), Code::kNotFound));
  EXPECT_THAT(ModelNames(kTeamB), IsEmpty());
  StatusOr<Page<v1::SceneModel>> versions = store_->ListModels(kTeamB, "kitchen", {});
  ASSERT_TRUE(IsOk(versions));
  EXPECT_THAT(versions->items, IsEmpty());
  StatusOr<std::map<std::string, int64_t>> latest_b = store_->LatestModelVersions(kTeamB);
  ASSERT_TRUE(IsOk(latest_b));
  EXPECT_THAT(*latest_b, IsEmpty());
  EXPECT_THAT(ModelNames(kTeamA), ElementsAre("kitchen", "office"));  // all still there
}

TEST_P(Namespaces, DemonstrationsAndTheirIdempotencyKeysArePerNamespace) {
  StatusOr<v1::Demonstration> a = store_->PutDemonstration(kTeamA, Demo("kitchen", 2, 1, "up-1"));
  ASSERT_TRUE(IsOk(a));
  EXPECT_EQ(a->namespace_(), kTeamA);
  // The same key in team B is a new upload, even with other content: team B
  // must learn nothing of team A's upload from it.
  StatusOr<v1::Demonstration> b = store_->PutDemonstration(kTeamB, Demo("office", 3, 2, "up-1"));
  ASSERT_TRUE(IsOk(b));
  EXPECT_NE(b->id(), a->id());
  EXPECT_EQ(b->category(), "office");
  // In team A the key still names team A's upload.
  StatusOr<v1::Demonstration> retry =
      store_->PutDemonstration(kTeamA, Demo("kitchen", 2, 1, "up-1"));
  ASSERT_TRUE(IsOk(retry));
  EXPECT_EQ(retry->id(), a->id());

  EXPECT_TRUE(HasCode(store_->GetDemonstration(kTeamB, a->id(), false), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteDemonstration(kTeamB, a->id()), Code::kNotFound));
  StatusOr<Page<v1::Demonstration>> listed_b = store_->ListDemonstrations(kTeamB, "", {});
  ASSERT_TRUE(IsOk(listed_b));
  ASSERT_EQ(listed_b->items.size(), 1u);
  EXPECT_EQ(listed_b->items[0].id(), b->id());
  StatusOr<Page<v1::Demonstration>> kitchen_b = store_->ListDemonstrations(kTeamB, "kitchen", {});
  ASSERT_TRUE(IsOk(kitchen_b));
  EXPECT_THAT(kitchen_b->items, IsEmpty());
  StatusOr<std::vector<v1::Demonstration>> loaded_b = store_->LoadCategory(kTeamB, "kitchen");
  ASSERT_TRUE(IsOk(loaded_b));
  EXPECT_THAT(*loaded_b, IsEmpty());
  StatusOr<std::vector<v1::Demonstration>> loaded_a = store_->LoadCategory(kTeamA, "kitchen");
  ASSERT_TRUE(IsOk(loaded_a));
  ASSERT_EQ(loaded_a->size(), 1u);
  EXPECT_EQ((*loaded_a)[0].namespace_(), kTeamA);
}

TEST_P(Namespaces, AJobLearnsIntoTheNamespaceItWasAskedFor) {
  StatusOr<v1::Job> job = store_->CreateJob(kTeamB, LearnJob("kitchen"));
  ASSERT_TRUE(IsOk(job));
  EXPECT_EQ(job->namespace_(), kTeamB);
  EXPECT_TRUE(HasCode(store_->GetJob(kTeamA, job->id()), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->CancelJob(kTeamA, job->id()), Code::kNotFound));
  StatusOr<Page<v1::Job>> jobs_a = store_->ListJobs(kTeamA, "", {});
  ASSERT_TRUE(IsOk(jobs_a));
  EXPECT_THAT(jobs_a->items, IsEmpty());
  ASSERT_TRUE(IsOk(store_->PutModel(kTeamA, Model("kitchen", 1))));

  // A worker serves every namespace: the job it claims says which.
  StatusOr<std::optional<v1::Job>> claimed = store_->ClaimJob("worker-1", seconds(60));
  ASSERT_TRUE(IsOk(claimed));
  ASSERT_TRUE(claimed->has_value());
  EXPECT_EQ((*claimed)->namespace_(), kTeamB);
  StatusOr<v1::SceneModel> learned =
      store_->CompleteJob("worker-1", **claimed, Model("kitchen", 2));
  ASSERT_TRUE(IsOk(learned));
  EXPECT_EQ(learned->namespace_(), kTeamB);
  EXPECT_EQ(learned->version(), 1);  // team B's numbering, not team A's

  StatusOr<v1::SceneModel> newest_a = store_->GetModel(kTeamA, "kitchen", 0, false);
  ASSERT_TRUE(IsOk(newest_a));
  EXPECT_EQ(newest_a->version(), 1);
  EXPECT_TRUE(newest_a->job_id().empty());  // untouched by team B's job
  StatusOr<v1::Job> done = store_->GetJob(kTeamB, job->id());
  ASSERT_TRUE(IsOk(done));
  EXPECT_EQ(done->state(), v1::JOB_STATE_SUCCEEDED);
}

TEST_P(Namespaces, EnvironmentsAndSearchSessionsArePerNamespace) {
  StatusOr<v1::Environment> lab_a = store_->PutEnvironment(kTeamA, Environment("lab", 1));
  ASSERT_TRUE(IsOk(lab_a));
  EXPECT_EQ(lab_a->namespace_(), kTeamA);
  EXPECT_TRUE(HasCode(store_->GetEnvironment(kTeamB, "lab", 0, false), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->DeleteEnvironment(kTeamB, "lab", 0), Code::kNotFound));
  StatusOr<Page<v1::Environment>> listed_b = store_->ListEnvironments(kTeamB, {});
  ASSERT_TRUE(IsOk(listed_b));
  EXPECT_THAT(listed_b->items, IsEmpty());
  StatusOr<v1::Environment> lab_b = store_->PutEnvironment(kTeamB, Environment("lab", 2));
  ASSERT_TRUE(IsOk(lab_b));
  EXPECT_EQ(lab_b->version(), 1);

  StatusOr<v1::SearchSession> session = store_->CreateSearch(kTeamA, Search(1));
  ASSERT_TRUE(IsOk(session));
  EXPECT_EQ(session->namespace_(), kTeamA);
  EXPECT_TRUE(HasCode(store_->GetSearch(kTeamB, session->id()), Code::kNotFound));
  v1::SearchSession changed = *session;
  changed.set_state(v1::SEARCH_ENDED);
  EXPECT_TRUE(HasCode(store_->UpdateSearch(kTeamB, changed), Code::kNotFound));
  StatusOr<v1::SearchSession> unchanged = store_->GetSearch(kTeamA, session->id());
  ASSERT_TRUE(IsOk(unchanged));
  EXPECT_EQ(unchanged->state(), session->state());
  EXPECT_EQ(unchanged->revision(), 1);
}

TEST_P(Namespaces, AnEmptyNamespaceIsRefused) {
  EXPECT_TRUE(HasCode(store_->PutModel("", Model("kitchen", 1)), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->GetModel("", "kitchen", 0, false), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->PutDemonstration("", Demo("kitchen", 1, 1)), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->CreateJob("", LearnJob("kitchen")), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->PutEnvironment("", Environment("lab", 1)), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->CreateSearch("", Search(1)), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->LatestModelVersions(""), Code::kInvalidArgument));
  EXPECT_THAT(ModelNames(kDefaultNamespace), IsEmpty());  // nothing was written
}

TEST_P(Namespaces, ExportAndImportKeepEveryRecordsNamespace) {
  ASSERT_TRUE(IsOk(store_->PutModel(kTeamA, Model("kitchen", 1))));
  ASSERT_TRUE(IsOk(store_->PutModel(kTeamB, Model("kitchen", 2))));
  ASSERT_TRUE(IsOk(store_->PutModel(kTeamB, Model("kitchen", 3))));
  ASSERT_TRUE(IsOk(store_->PutDemonstration(kTeamB, Demo("kitchen", 2, 1, "up-1"))));
  ASSERT_TRUE(IsOk(store_->PutEnvironment(kTeamA, Environment("lab", 1))));
  ASSERT_TRUE(IsOk(store_->CreateSearch(kTeamB, Search(1))));
  ASSERT_TRUE(IsOk(store_->CreateJob(kTeamA, LearnJob("kitchen"))));
  std::vector<v1::StoreRecord> records;
  ASSERT_TRUE(IsOk(store_->ExportRecords([&](const v1::StoreRecord& record) {
    records.push_back(record);
    return Status::Ok();
  })));

  TempDir other_dir;
  StatusOr<std::unique_ptr<ModelStore>> other =
      OpenModelStore(GetParam().fresh_url(other_dir.path()));
  ASSERT_TRUE(IsOk(other));
  size_t next = 0;
  ASSERT_TRUE(IsOk((*other)->ImportRecords([&]() -> StatusOr<std::optional<v1::StoreRecord>> {
    if (next == records.size()) return std::optional<v1::StoreRecord>();
    return std::optional<v1::StoreRecord>(records[next++]);
  })));
  StatusOr<std::map<std::string, int64_t>> latest_b = (*other)->LatestModelVersions(kTeamB);
  ASSERT_TRUE(IsOk(latest_b));
  EXPECT_THAT(*latest_b, ElementsAre(Pair("kitchen", 2)));
  EXPECT_TRUE(IsOk((*other)->GetEnvironment(kTeamA, "lab", 1, false)));
  EXPECT_TRUE(HasCode((*other)->GetEnvironment(kTeamB, "lab", 1, false), Code::kNotFound));
  // The counters came along per namespace.
  StatusOr<v1::SceneModel> a2 = (*other)->PutModel(kTeamA, Model("kitchen", 4));
  ASSERT_TRUE(IsOk(a2));
  EXPECT_EQ(a2->version(), 2);
  // The idempotency key still belongs to team B only.
  StatusOr<v1::Demonstration> retry =
      (*other)->PutDemonstration(kTeamB, Demo("kitchen", 2, 1, "up-1"));
  ASSERT_TRUE(IsOk(retry));
  StatusOr<Page<v1::Demonstration>> demos_b = (*other)->ListDemonstrations(kTeamB, "", {});
  ASSERT_TRUE(IsOk(demos_b));
  EXPECT_EQ(demos_b->items.size(), 1u);
  StatusOr<Page<v1::Job>> jobs_a = (*other)->ListJobs(kTeamA, "", {});
  ASSERT_TRUE(IsOk(jobs_a));
  EXPECT_EQ(jobs_a->items.size(), 1u);

  // A file from before namespaces (records without one) lands in the default.
  std::vector<v1::StoreRecord> legacy;
  for (v1::StoreRecord record : records) {
    if (record.has_model() && record.model().namespace_() == kTeamB) {
      record.mutable_model()->clear_namespace_();
      legacy.push_back(record);
    }
  }
  ASSERT_EQ(legacy.size(), 2u);
  TempDir old_dir;
  StatusOr<std::unique_ptr<ModelStore>> old = OpenModelStore(GetParam().fresh_url(old_dir.path()));
  ASSERT_TRUE(IsOk(old));
  next = 0;
  ASSERT_TRUE(IsOk((*old)->ImportRecords([&]() -> StatusOr<std::optional<v1::StoreRecord>> {
    if (next == legacy.size()) return std::optional<v1::StoreRecord>();
    return std::optional<v1::StoreRecord>(legacy[next++]);
  })));
  StatusOr<std::map<std::string, int64_t>> latest_default =
      (*old)->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest_default));
  EXPECT_THAT(*latest_default, ElementsAre(Pair("kitchen", 2)));
}

INSTANTIATE_TEST_SUITE_P(Backends, Namespaces, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
