// ModelStore contract: search sessions, their revisions and their expiry.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>

#include "assertions.h"
#include "backends.h"
#include "storage/records.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using std::chrono::system_clock;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

constexpr std::string_view kUnknownId = "search-00000000000000000000000000000000";
// As a cut-off: nothing was last updated before it.
constexpr system_clock::time_point kNever{};

system_clock::time_point TimeOf(const google::protobuf::Timestamp& timestamp) {
  return system_clock::time_point(std::chrono::microseconds(TimestampToMicros(timestamp)));
}

constexpr std::chrono::microseconds kTick(1);  // the stores' timestamp resolution

// Returns once the wall clock has reached `time`, so that what is written
// next is stamped `time` or later.
void WaitUntil(system_clock::time_point time) {
  while (system_clock::now() < time) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

class Searches : public StoreTest {
 protected:
  v1::SearchSession Create(const v1::SearchSession& session) {
    StatusOr<v1::SearchSession> created = store_->CreateSearch(kDefaultNamespace, session);
    EXPECT_TRUE(IsOk(created));
    return created.ok() ? *created : v1::SearchSession();
  }

  v1::SearchSession Get(const std::string& id) {
    StatusOr<v1::SearchSession> session = store_->GetSearch(kDefaultNamespace, id);
    EXPECT_TRUE(IsOk(session));
    return session.ok() ? *session : v1::SearchSession();
  }

  v1::SearchSession Update(const v1::SearchSession& session) {
    StatusOr<v1::SearchSession> updated = store_->UpdateSearch(kDefaultNamespace, session);
    EXPECT_TRUE(IsOk(updated));
    return updated.ok() ? *updated : v1::SearchSession();
  }

  // A session created in `state`.
  v1::SearchSession CreateIn(v1::SearchState state, int seed) {
    v1::SearchSession session = Search(seed);
    session.set_state(state);
    return Create(session);
  }
};

TEST_P(Searches, CreateSetsIdRevisionOneAndTimestamps) {
  v1::SearchSession request = Search(1);
  request.set_id("chosen-by-the-client");  // ignored, like the revision and timestamps
  request.set_revision(7);
  request.mutable_created_at()->set_seconds(5);
  request.mutable_updated_at()->set_seconds(6);
  const v1::SearchSession created = Create(request);

  EXPECT_THAT(created.id(), MatchesRegex("search-[0-9a-f]{32}"));
  EXPECT_EQ(created.revision(), 1);
  EXPECT_GT(created.created_at().seconds(), 1'600'000'000);
  EXPECT_TRUE(ProtoEqual(created.created_at(), created.updated_at()));
  v1::SearchSession expected = Search(1);
  expected.set_id(created.id());
  expected.set_revision(1);
  *expected.mutable_created_at() = created.created_at();
  *expected.mutable_updated_at() = created.updated_at();
  expected.set_namespace_(std::string(kDefaultNamespace));
  EXPECT_TRUE(ProtoEqual(expected, created));
  EXPECT_TRUE(ProtoEqual(created, Get(created.id())));
}

TEST_P(Searches, IdsDiffer) {
  const v1::SearchSession first = Create(Search(1));
  const v1::SearchSession second = Create(Search(1));
  EXPECT_NE(first.id(), second.id());
  EXPECT_EQ(Get(first.id()).id(), first.id());
  EXPECT_EQ(Get(second.id()).id(), second.id());
}

TEST_P(Searches, UnknownSessionIsNotFound) {
  StatusOr<v1::SearchSession> missing = store_->GetSearch(kDefaultNamespace, kUnknownId);
  EXPECT_TRUE(HasCode(missing, Code::kNotFound));
  EXPECT_THAT(missing.status().message(), HasSubstr(std::string(kUnknownId)));
  v1::SearchSession unknown = Search(1);
  unknown.set_id(std::string(kUnknownId));
  unknown.set_revision(1);
  EXPECT_TRUE(HasCode(store_->UpdateSearch(kDefaultNamespace, unknown), Code::kNotFound));
}

TEST_P(Searches, UpdateReplacesTheSessionAndCountsTheRevisionUp) {
  const v1::SearchSession created = Create(Search(1));
  WaitUntil(TimeOf(created.updated_at()) + kTick);
  v1::SearchSession changed = created;
  changed.set_views_requested(3);
  changed.set_state(v1::SEARCH_COMPLETE);
  changed.mutable_robot()->set_yaw_deg(90.0);
  changed.mutable_created_at()->set_seconds(1);  // ignored: a session keeps its creation time
  const v1::SearchSession updated = Update(changed);

  EXPECT_EQ(updated.revision(), 2);
  EXPECT_TRUE(ProtoEqual(created.created_at(), updated.created_at()));
  EXPECT_GT(TimeOf(updated.updated_at()), TimeOf(created.updated_at()));
  v1::SearchSession expected = changed;
  expected.set_revision(2);
  *expected.mutable_created_at() = created.created_at();
  *expected.mutable_updated_at() = updated.updated_at();
  EXPECT_TRUE(ProtoEqual(expected, updated));
  EXPECT_TRUE(ProtoEqual(updated, Get(created.id())));

  EXPECT_EQ(Update(updated).revision(), 3);
}

TEST_P(Searches, SecondUpdateFromTheSameReadIsAbortedAndLosesNothing) {
  const v1::SearchSession created = Create(Search(1));
  v1::SearchSession first = Get(created.id());
  v1::SearchSession second = Get(created.id());
  first.set_views_requested(1);
  second.add_found_objects()->set_type("Plate");

  ASSERT_EQ(Update(first).revision(), 2);
  StatusOr<v1::SearchSession> stale = store_->UpdateSearch(kDefaultNamespace, second);
  EXPECT_TRUE(HasCode(stale, Code::kAborted));
  EXPECT_THAT(stale.status().message(), HasSubstr("changed"));
  const v1::SearchSession after_refusal = Get(created.id());
  EXPECT_EQ(after_refusal.revision(), 2);
  EXPECT_EQ(after_refusal.views_requested(), 1);
  EXPECT_EQ(after_refusal.found_objects_size(), 1);  // the refused write left no trace

  // The loser re-reads and retries; both changes are kept.
  v1::SearchSession retry = after_refusal;
  retry.add_found_objects()->set_type("Plate");
  EXPECT_EQ(Update(retry).revision(), 3);
  const v1::SearchSession final_state = Get(created.id());
  EXPECT_EQ(final_state.views_requested(), 1);
  ASSERT_EQ(final_state.found_objects_size(), 2);
  EXPECT_EQ(final_state.found_objects(1).type(), "Plate");
}

TEST_P(Searches, SessionsAreUpdatedIndependently) {
  const v1::SearchSession first = Create(Search(1));
  const v1::SearchSession second = Create(Search(2));
  v1::SearchSession first_changed = first;
  first_changed.set_views_requested(5);
  ASSERT_EQ(Update(first_changed).revision(), 2);
  EXPECT_TRUE(ProtoEqual(second, Get(second.id())));

  // The other session's revision is its own: revision 1 is still current.
  v1::SearchSession second_changed = second;
  second_changed.set_views_requested(7);
  EXPECT_EQ(Update(second_changed).revision(), 2);
  EXPECT_EQ(Get(first.id()).views_requested(), 5);
  EXPECT_EQ(Get(first.id()).seed(), 1u);
  EXPECT_EQ(Get(second.id()).views_requested(), 7);
  EXPECT_EQ(Get(second.id()).seed(), 2u);
}

// Replicas serving one robot: each re-reads and retries when refused, and
// every increment arrives.
TEST_P(Searches, ConcurrentReadModifyWritesThroughTwoHandlesLoseNoUpdate) {
  const v1::SearchSession created = Create(Search(1));
  std::unique_ptr<ModelStore> other = OpenAgain();
  ASSERT_NE(other, nullptr);
  constexpr int kThreadsPerStore = 2;
  constexpr int kIncrementsPerThread = 10;
  std::mutex mu;
  std::vector<std::thread> threads;
  for (ModelStore* store : {store_.get(), other.get()}) {
    for (int t = 0; t < kThreadsPerStore; ++t) {
      threads.emplace_back([&, store] {
        for (int i = 0; i < kIncrementsPerThread; ++i) {
          for (int attempt = 0; attempt < 1000; ++attempt) {
            StatusOr<v1::SearchSession> read = store->GetSearch(kDefaultNamespace, created.id());
            if (read.ok()) read->set_views_requested(read->views_requested() + 1);
            StatusOr<v1::SearchSession> written =
                read.ok() ? store->UpdateSearch(kDefaultNamespace, *read) : read.status();
            if (written.status().code() == Code::kAborted) continue;  // re-read and retry
            std::lock_guard lock(mu);
            EXPECT_TRUE(IsOk(written));
            break;
          }
        }
      });
    }
  }
  for (std::thread& thread : threads) thread.join();

  constexpr int kTotal = 2 * kThreadsPerStore * kIncrementsPerThread;
  const v1::SearchSession final_state = Get(created.id());
  EXPECT_EQ(final_state.views_requested(), kTotal);
  EXPECT_EQ(final_state.revision(), 1 + kTotal);
}

TEST_P(Searches, CountActiveCountsOnlyActiveSessionsPerNamespaceAndInAll) {
  auto count = [&](std::string_view space) {
    StatusOr<int64_t> n = store_->CountActiveSearches(space);
    EXPECT_TRUE(IsOk(n));
    return n.ok() ? *n : -1;
  };
  EXPECT_EQ(count(kDefaultNamespace), 0);
  EXPECT_EQ(count(""), 0);
  Create(Search(1));
  const v1::SearchSession ending = Create(Search(2));
  CreateIn(v1::SEARCH_COMPLETE, 3);
  CreateIn(v1::SEARCH_EXPIRED, 4);
  ASSERT_TRUE(IsOk(store_->CreateSearch("lab-b", Search(5))));
  EXPECT_EQ(count(kDefaultNamespace), 2);
  EXPECT_EQ(count("lab-b"), 1);
  EXPECT_EQ(count("lab-c"), 0);
  EXPECT_EQ(count(""), 3);

  v1::SearchSession ended = ending;
  ended.set_state(v1::SEARCH_ENDED);
  Update(ended);
  EXPECT_EQ(count(kDefaultNamespace), 1);
  EXPECT_EQ(count(""), 2);
}

TEST_P(Searches, ExpireMarksIdleActiveSessionsExpiredAndNothingElse) {
  const v1::SearchSession idle = Create(Search(1));
  const v1::SearchSession complete = CreateIn(v1::SEARCH_COMPLETE, 2);
  const v1::SearchSession ended = CreateIn(v1::SEARCH_ENDED, 3);
  const system_clock::time_point cutoff = TimeOf(ended.updated_at()) + kTick;
  WaitUntil(cutoff);
  const v1::SearchSession fresh = Create(Search(4));
  ASSERT_GE(TimeOf(fresh.updated_at()), cutoff);

  StatusOr<int> expired = store_->ExpireSearches(cutoff, kNever);
  ASSERT_TRUE(IsOk(expired));
  EXPECT_EQ(*expired, 1);
  // Expired in column and body alike, with a new revision; updated_at stays
  // the robot's last change.
  v1::SearchSession expected = idle;
  expected.set_state(v1::SEARCH_EXPIRED);
  expected.set_revision(2);
  EXPECT_TRUE(ProtoEqual(expected, Get(idle.id())));
  EXPECT_TRUE(ProtoEqual(complete, Get(complete.id())));
  EXPECT_TRUE(ProtoEqual(ended, Get(ended.id())));
  EXPECT_TRUE(ProtoEqual(fresh, Get(fresh.id())));

  // A replica still holding the active session cannot revive it unknowingly.
  v1::SearchSession late = idle;
  late.set_views_requested(1);
  EXPECT_TRUE(HasCode(store_->UpdateSearch(kDefaultNamespace, late), Code::kAborted));
  EXPECT_EQ(Get(idle.id()).state(), v1::SEARCH_EXPIRED);

  // Expired sessions are not ACTIVE: a second run finds nothing.
  StatusOr<int> again = store_->ExpireSearches(cutoff, kNever);
  ASSERT_TRUE(IsOk(again));
  EXPECT_EQ(*again, 0);
}

TEST_P(Searches, DeleteBeforeRemovesOldSessionsOfAnyState) {
  const v1::SearchSession active = Create(Search(1));
  const v1::SearchSession complete = CreateIn(v1::SEARCH_COMPLETE, 2);
  const v1::SearchSession ended = CreateIn(v1::SEARCH_ENDED, 3);
  const system_clock::time_point cutoff = TimeOf(ended.updated_at()) + kTick;
  WaitUntil(cutoff);
  const v1::SearchSession fresh = Create(Search(4));
  ASSERT_GE(TimeOf(fresh.updated_at()), cutoff);

  StatusOr<int> expired = store_->ExpireSearches(cutoff, cutoff);
  ASSERT_TRUE(IsOk(expired));
  EXPECT_EQ(*expired, 0);  // deleted, not counted as expired
  for (const v1::SearchSession* old : {&active, &complete, &ended}) {
    EXPECT_TRUE(HasCode(store_->GetSearch(kDefaultNamespace, old->id()), Code::kNotFound))
        << old->id();
  }
  EXPECT_TRUE(ProtoEqual(fresh, Get(fresh.id())));
}

TEST_P(Searches, ExpiredSessionsAreDeletedCountingFromTheirLastChange) {
  const v1::SearchSession session = Create(Search(1));
  const system_clock::time_point cutoff = TimeOf(session.updated_at()) + kTick;
  WaitUntil(cutoff);
  StatusOr<int> expired = store_->ExpireSearches(cutoff, kNever);
  ASSERT_TRUE(IsOk(expired));
  ASSERT_EQ(*expired, 1);

  // Expiring was no change by the robot, so the same cut-off deletes it.
  ASSERT_TRUE(IsOk(store_->ExpireSearches(kNever, cutoff)));
  EXPECT_TRUE(HasCode(store_->GetSearch(kDefaultNamespace, session.id()), Code::kNotFound));
}

TEST_P(Searches, ExpireOnAnEmptyStoreDoesNothing) {
  StatusOr<int> expired = store_->ExpireSearches(system_clock::now(), system_clock::now());
  ASSERT_TRUE(IsOk(expired));
  EXPECT_EQ(*expired, 0);
}

INSTANTIATE_TEST_SUITE_P(Backends, Searches, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
