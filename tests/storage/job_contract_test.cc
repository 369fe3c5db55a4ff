// ModelStore contract: learning jobs, their leases and their completion.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "assertions.h"
#include "backends.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using std::chrono::seconds;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

constexpr seconds kLease(60);

class Jobs : public StoreTest {
 protected:
  v1::Job Create(const std::string& category) {
    StatusOr<v1::Job> job = store_->CreateJob(kDefaultNamespace, LearnJob(category));
    EXPECT_TRUE(IsOk(job));
    return job.ok() ? *job : v1::Job();
  }

  // The job `worker` claims, or an empty Job (and a failure) if none.
  v1::Job Claim(const std::string& worker, seconds lease = kLease) {
    StatusOr<std::optional<v1::Job>> job = store_->ClaimJob(worker, lease);
    EXPECT_TRUE(IsOk(job));
    EXPECT_TRUE(job.ok() && job->has_value()) << worker << " found nothing to claim";
    return job.ok() && job->has_value() ? **job : v1::Job();
  }

  bool NothingToClaim(const std::string& worker) {
    StatusOr<std::optional<v1::Job>> job = store_->ClaimJob(worker, kLease);
    EXPECT_TRUE(IsOk(job));
    return job.ok() && !job->has_value();
  }

  v1::Job Get(const std::string& id) {
    StatusOr<v1::Job> job = store_->GetJob(kDefaultNamespace, id);
    EXPECT_TRUE(IsOk(job));
    return job.ok() ? *job : v1::Job();
  }
};

TEST_P(Jobs, CreateQueuesTheRequest) {
  const v1::Job job = Create("breakfast");
  EXPECT_THAT(job.id(), MatchesRegex("job-[0-9a-f]{16}"));
  EXPECT_EQ(job.state(), v1::JOB_STATE_QUEUED);
  EXPECT_EQ(job.category(), "breakfast");
  EXPECT_TRUE(ProtoEqual(LearnJob("breakfast").request(), job.request()));
  EXPECT_GT(job.created_at().seconds(), 1'600'000'000);
  EXPECT_FALSE(job.has_started_at());
  EXPECT_TRUE(ProtoEqual(job, Get(job.id())));
}

TEST_P(Jobs, CreateTakesOnlyRequestAndCategory) {
  v1::Job request = LearnJob("breakfast");
  request.set_category("");  // falls back to the request's category
  request.set_state(v1::JOB_STATE_SUCCEEDED);
  request.set_model_version(7);
  StatusOr<v1::Job> job = store_->CreateJob(kDefaultNamespace, request);
  ASSERT_TRUE(IsOk(job));
  EXPECT_EQ(job->category(), "breakfast");
  EXPECT_EQ(job->state(), v1::JOB_STATE_QUEUED);
  EXPECT_EQ(job->model_version(), 0);
}

TEST_P(Jobs, UnknownJobIsNotFound) {
  EXPECT_TRUE(HasCode(store_->GetJob(kDefaultNamespace, "job-0000000000000000"), Code::kNotFound));
  EXPECT_TRUE(
      HasCode(store_->CancelJob(kDefaultNamespace, "job-0000000000000000"), Code::kNotFound));
  v1::Job unknown = LearnJob("breakfast");
  unknown.set_id("job-0000000000000000");
  unknown.set_state(v1::JOB_STATE_RUNNING);
  EXPECT_TRUE(HasCode(store_->UpdateJob("w1", unknown, kLease), Code::kNotFound));
}

TEST_P(Jobs, ClaimTakesTheOldestQueuedJobOnce) {
  const v1::Job first = Create("breakfast");
  const v1::Job second = Create("dinner");

  const v1::Job claimed = Claim("w1");
  EXPECT_EQ(claimed.id(), first.id());
  EXPECT_EQ(claimed.state(), v1::JOB_STATE_RUNNING);
  EXPECT_TRUE(claimed.has_started_at());
  EXPECT_TRUE(ProtoEqual(claimed, Get(first.id())));

  EXPECT_EQ(Claim("w2").id(), second.id());
  EXPECT_TRUE(NothingToClaim("w1"));
  EXPECT_TRUE(NothingToClaim("w3"));
}

// One team's long queue does not hold another's job behind all of it: the
// namespace whose last claim is the longest ago goes first.
TEST_P(Jobs, NamespacesTakeTurnsAtClaims) {
  std::vector<std::string> team_a;
  for (const char* category : {"a1", "a2", "a3"}) {
    StatusOr<v1::Job> job = store_->CreateJob("team-a", LearnJob(category));
    ASSERT_TRUE(IsOk(job));
    team_a.push_back(job->id());
  }
  StatusOr<v1::Job> b1 = store_->CreateJob("team-b", LearnJob("b1"));
  StatusOr<v1::Job> b2 = store_->CreateJob("team-b", LearnJob("b2"));
  ASSERT_TRUE(IsOk(b1) && IsOk(b2));
  std::vector<std::string> order;
  for (int i = 0; i < 5; ++i) order.push_back(Claim("w" + std::to_string(i)).id());
  EXPECT_EQ(order, (std::vector<std::string>{team_a[0], b1->id(), team_a[1], b2->id(), team_a[2]}));
  EXPECT_TRUE(NothingToClaim("w9"));
}

TEST_P(Jobs, QueuedAndRunningJobsAreCountedPerNamespace) {
  Create("breakfast");
  const v1::Job running = Claim("w1");
  Create("dinner");
  const v1::Job cancelled = Create("lunch");
  ASSERT_TRUE(IsOk(store_->CancelJob(kDefaultNamespace, cancelled.id())));
  ASSERT_TRUE(IsOk(store_->CreateJob("team-b", LearnJob("b1"))));
  StatusOr<int64_t> mine = store_->CountUnfinishedJobs(kDefaultNamespace);
  ASSERT_TRUE(IsOk(mine));
  EXPECT_EQ(*mine, 2) << "one running, one queued; the cancelled one is finished";
  StatusOr<int64_t> all = store_->CountUnfinishedJobs("");
  ASSERT_TRUE(IsOk(all));
  EXPECT_EQ(*all, 3);
  v1::Job failed = running;
  failed.set_state(v1::JOB_STATE_FAILED);
  ASSERT_TRUE(IsOk(store_->UpdateJob("w1", failed, kLease)));
  EXPECT_EQ(*store_->CountUnfinishedJobs(kDefaultNamespace), 1);
}

TEST_P(Jobs, NothingQueuedMeansNothingToClaim) { EXPECT_TRUE(NothingToClaim("w1")); }

TEST_P(Jobs, ClaimNeedsAWorkerAndASaneLease) {
  Create("breakfast");
  EXPECT_TRUE(HasCode(store_->ClaimJob("", kLease), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->ClaimJob("w1", seconds(-1)), Code::kInvalidArgument));
  EXPECT_TRUE(HasCode(store_->ClaimJob("w1", seconds(1'000'000'000'000)), Code::kInvalidArgument));
  EXPECT_TRUE(IsOk(store_->ClaimJob("w1", kLease)));
}

TEST_P(Jobs, ExpiredLeaseIsTakenOverAndTheOldHolderLocksOut) {
  const v1::Job job = Create("breakfast");
  v1::Job dead = Claim("w1", seconds(0));  // the lease runs out at once
  ASSERT_EQ(dead.id(), job.id());

  const v1::Job taken = Claim("w2");
  EXPECT_EQ(taken.id(), job.id());
  EXPECT_EQ(taken.state(), v1::JOB_STATE_RUNNING);

  dead.mutable_progress()->set_fraction(0.5);
  Status late = store_->UpdateJob("w1", dead, kLease);
  EXPECT_TRUE(HasCode(late, Code::kFailedPrecondition));
  EXPECT_THAT(late.message(), HasSubstr(job.id()));
  EXPECT_TRUE(
      HasCode(store_->CompleteJob("w1", dead, Model("breakfast", 1)), Code::kFailedPrecondition));
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 0, false), Code::kNotFound));

  EXPECT_TRUE(IsOk(store_->UpdateJob("w2", taken, kLease)));
}

TEST_P(Jobs, UpdateWritesProgressAndRenewsTheLease) {
  Create("breakfast");
  v1::Job job = Claim("w1", seconds(0));
  job.mutable_progress()->set_stage("learning");
  job.mutable_progress()->set_fraction(0.25);
  job.set_model_version(12);  // not UpdateJob's to write
  ASSERT_TRUE(IsOk(store_->UpdateJob("w1", job, kLease)));

  EXPECT_TRUE(NothingToClaim("w2"));  // renewed from 0 s to 60 s
  const v1::Job stored = Get(job.id());
  EXPECT_EQ(stored.state(), v1::JOB_STATE_RUNNING);
  EXPECT_EQ(stored.progress().stage(), "learning");
  EXPECT_DOUBLE_EQ(stored.progress().fraction(), 0.25);
  EXPECT_EQ(stored.model_version(), 0);
}

TEST_P(Jobs, UpdateToFailedFinishesTheJob) {
  Create("breakfast");
  v1::Job job = Claim("w1");
  job.set_state(v1::JOB_STATE_FAILED);
  job.set_error_code(9);
  job.set_error_message("no demonstrations");
  ASSERT_TRUE(IsOk(store_->UpdateJob("w1", job, kLease)));

  const v1::Job stored = Get(job.id());
  EXPECT_EQ(stored.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(stored.error_code(), 9);
  EXPECT_EQ(stored.error_message(), "no demonstrations");
  EXPECT_TRUE(stored.has_finished_at());
  EXPECT_TRUE(NothingToClaim("w2"));
  job.set_state(v1::JOB_STATE_RUNNING);
  EXPECT_TRUE(HasCode(store_->UpdateJob("w1", job, kLease), Code::kFailedPrecondition));
}

TEST_P(Jobs, UpdateCannotSucceedOrQueueAJob) {
  Create("breakfast");
  v1::Job job = Claim("w1");
  for (v1::JobState state : {v1::JOB_STATE_SUCCEEDED, v1::JOB_STATE_QUEUED,
                             v1::JOB_STATE_UNSPECIFIED, v1::JOB_STATE_CANCELLED}) {
    job.set_state(state);
    EXPECT_TRUE(HasCode(store_->UpdateJob("w1", job, kLease), Code::kInvalidArgument))
        << v1::JobState_Name(state);
  }
  EXPECT_EQ(Get(job.id()).state(), v1::JOB_STATE_RUNNING);
}

TEST_P(Jobs, CompleteWritesTheModelAndFinishesTheJobTogether) {
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", 1))));
  Create("breakfast");
  v1::Job job = Claim("w1");
  job.mutable_summary()->set_termination("converged");
  job.mutable_progress()->set_fraction(1.0);

  StatusOr<v1::SceneModel> model = store_->CompleteJob("w1", job, Model("breakfast", 2));
  ASSERT_TRUE(IsOk(model));
  EXPECT_EQ(model->version(), 2);
  EXPECT_EQ(model->job_id(), job.id());

  const v1::Job done = Get(job.id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(done.model_version(), 2);
  EXPECT_EQ(done.summary().termination(), "converged");
  EXPECT_TRUE(done.has_finished_at());

  StatusOr<v1::SceneModel> stored = store_->GetModel(kDefaultNamespace, "breakfast", 0, true);
  ASSERT_TRUE(IsOk(stored));
  EXPECT_TRUE(ProtoEqual(*model, *stored));
  EXPECT_TRUE(NothingToClaim("w2"));
  EXPECT_TRUE(
      HasCode(store_->CompleteJob("w1", job, Model("breakfast", 3)), Code::kFailedPrecondition));
}

TEST_P(Jobs, CompleteNeverReusesADeletedVersionNumber) {
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", 1))));
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", 2))));
  ASSERT_TRUE(IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 2)));
  Create("breakfast");
  const v1::Job job = Claim("w1");
  StatusOr<v1::SceneModel> model = store_->CompleteJob("w1", job, Model("breakfast", 3));
  ASSERT_TRUE(IsOk(model));
  EXPECT_EQ(model->version(), 3);
  EXPECT_EQ(Get(job.id()).model_version(), 3);
}

TEST_P(Jobs, CompleteWithoutJobSummaryTakesTheModels) {
  Create("breakfast");
  const v1::Job job = Claim("w1");
  ASSERT_TRUE(IsOk(store_->CompleteJob("w1", job, Model("breakfast", 5))));
  EXPECT_EQ(Get(job.id()).summary().brief_report(), "seed 5");
}

TEST_P(Jobs, CompleteAfterCancelWritesNoModel) {
  Create("breakfast");
  const v1::Job job = Claim("w1");
  StatusOr<v1::Job> cancelled = store_->CancelJob(kDefaultNamespace, job.id());
  ASSERT_TRUE(IsOk(cancelled));

  StatusOr<v1::SceneModel> model = store_->CompleteJob("w1", job, Model("breakfast", 1));
  EXPECT_TRUE(HasCode(model, Code::kFailedPrecondition));
  EXPECT_THAT(model.status().message(), HasSubstr("CANCELLED"));
  EXPECT_TRUE(HasCode(store_->GetModel(kDefaultNamespace, "breakfast", 0, false), Code::kNotFound));
  StatusOr<std::map<std::string, int64_t>> latest = store_->LatestModelVersions(kDefaultNamespace);
  ASSERT_TRUE(IsOk(latest));
  EXPECT_TRUE(latest->empty());
  EXPECT_EQ(Get(job.id()).state(), v1::JOB_STATE_CANCELLED);
}

TEST_P(Jobs, CompleteWithAnInvalidModelLeavesTheJobRunning) {
  Create("breakfast");
  const v1::Job job = Claim("w1");
  EXPECT_TRUE(HasCode(store_->CompleteJob("w1", job, Model("", 1)), Code::kInvalidArgument));
  EXPECT_EQ(Get(job.id()).state(), v1::JOB_STATE_RUNNING);
}

TEST_P(Jobs, CancelFinishesQueuedAndRunningJobsOnly) {
  const v1::Job queued = Create("breakfast");
  StatusOr<v1::Job> cancelled = store_->CancelJob(kDefaultNamespace, queued.id());
  ASSERT_TRUE(IsOk(cancelled));
  EXPECT_EQ(cancelled->state(), v1::JOB_STATE_CANCELLED);
  EXPECT_TRUE(cancelled->has_finished_at());
  EXPECT_TRUE(ProtoEqual(*cancelled, Get(queued.id())));
  EXPECT_TRUE(NothingToClaim("w1"));

  Create("breakfast");
  const v1::Job running = Claim("w1");
  ASSERT_TRUE(IsOk(store_->CompleteJob("w1", running, Model("breakfast", 1))));
  const v1::Job succeeded = Get(running.id());
  StatusOr<v1::Job> unchanged = store_->CancelJob(kDefaultNamespace, running.id());
  ASSERT_TRUE(IsOk(unchanged));
  EXPECT_TRUE(ProtoEqual(succeeded, *unchanged));
  EXPECT_TRUE(ProtoEqual(succeeded, Get(running.id())));
}

TEST_P(Jobs, ReleaseRequeuesOnlyThatWorkersJobs) {
  const v1::Job first = Create("breakfast");
  const v1::Job second = Create("dinner");
  const v1::Job held = Claim("w1");
  Claim("w2");
  ASSERT_TRUE(IsOk(store_->ReleaseJobs("w1")));

  const v1::Job released = Get(first.id());
  EXPECT_EQ(released.state(), v1::JOB_STATE_QUEUED);
  EXPECT_FALSE(released.has_started_at());
  EXPECT_EQ(Get(second.id()).state(), v1::JOB_STATE_RUNNING);
  EXPECT_EQ(Claim("w3").id(), first.id());
  EXPECT_TRUE(HasCode(store_->UpdateJob("w1", held, kLease), Code::kFailedPrecondition));
}

TEST_P(Jobs, ListIsNewestFirstFiltersByCategoryAndPages) {
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) ids.push_back(Create(i % 2 == 0 ? "breakfast" : "dinner").id());

  std::vector<std::string> listed;
  std::vector<size_t> page_sizes;
  PageRequest request{.page_size = 3};
  do {
    StatusOr<Page<v1::Job>> page = store_->ListJobs(kDefaultNamespace, "", request);
    ASSERT_TRUE(IsOk(page));
    page_sizes.push_back(page->items.size());
    for (const v1::Job& job : page->items) listed.push_back(job.id());
    request.page_token = page->next_page_token;
  } while (!request.page_token.empty() && page_sizes.size() < 10);
  EXPECT_EQ(page_sizes, (std::vector<size_t>{3, 3, 1}));
  EXPECT_EQ(listed, std::vector<std::string>(ids.rbegin(), ids.rend()));

  StatusOr<Page<v1::Job>> dinner = store_->ListJobs(kDefaultNamespace, "dinner", {});
  ASSERT_TRUE(IsOk(dinner));
  ASSERT_EQ(dinner->items.size(), 3u);
  EXPECT_EQ(dinner->items[0].id(), ids[5]);
  EXPECT_EQ(dinner->items[2].id(), ids[1]);

  EXPECT_TRUE(HasCode(store_->ListJobs(kDefaultNamespace, "", {.page_token = "0"}),
                      Code::kInvalidArgument));
}

INSTANTIATE_TEST_SUITE_P(Backends, Jobs, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
