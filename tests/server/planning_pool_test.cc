#include "server/planning_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sightline::server {
namespace {

using std::chrono::seconds;

// Waits until `done` holds; the pool's state changes on its own threads.
template <typename Predicate>
void AwaitState(Predicate done) {
  for (int i = 0; i < 5000 && !done(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(done());
}

TEST(PlanningPool, ACallAloneGetsItsStatusAndTheThreadsOfOneRequest) {
  PlanningPool pool({2, 4, 3});
  grpc::ServerContext context;
  const CallBudget budget(context, seconds(60));
  int threads = 0;
  const grpc::Status s = pool.Run(budget, [&](int t) {
    threads = t;
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "no such session");
  });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "no such session");
  EXPECT_EQ(threads, 3);
}

TEST(PlanningPool, CallsWaitInArrivalOrderAndThoseBeyondTheQueueAreRefused) {
  PlanningPool pool({1, 2, 4});
  grpc::ServerContext context;
  const CallBudget budget(context, seconds(60));
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::mutex mutex;
  std::vector<char> order;
  std::vector<int> threads_of(3, 0);
  auto call = [&](char name, int index, bool block) {
    return std::async(std::launch::async, [&, name, index, block] {
      return pool.Run(budget, [&, name, index, block](int threads) {
        if (block) released.wait();
        std::lock_guard lock(mutex);
        order.push_back(name);
        threads_of[static_cast<std::size_t>(index)] = threads;
        return grpc::Status::OK;
      });
    });
  };
  auto a = call('a', 0, true);
  AwaitState([&] { return pool.running() == 1; });
  auto b = call('b', 1, false);
  AwaitState([&] { return pool.queued() == 1; });
  auto c = call('c', 2, false);
  AwaitState([&] { return pool.queued() == 2; });

  bool refused_ran = false;
  const grpc::Status refused = pool.Run(budget, [&](int) {
    refused_ran = true;
    return grpc::Status::OK;
  });
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_NE(refused.error_message().find("--plan-queue"), std::string::npos)
      << refused.error_message();
  EXPECT_FALSE(refused_ran);
  EXPECT_EQ(pool.refused(), 1);

  release.set_value();
  EXPECT_TRUE(a.get().ok());
  EXPECT_TRUE(b.get().ok());
  EXPECT_TRUE(c.get().ok());
  EXPECT_EQ(order, (std::vector<char>{'a', 'b', 'c'}));
  // b started while c waited: one thread; c alone: the request's threads.
  EXPECT_EQ(threads_of[1], 1);
  EXPECT_EQ(threads_of[2], 4);
}

TEST(PlanningPool, ACallWhoseBudgetEndsWhileItWaitsReturnsWithoutRunning) {
  PlanningPool pool({1, 4, 1});
  grpc::ServerContext context;
  const CallBudget long_budget(context, seconds(60));
  const CallBudget spent_budget(context, seconds(0));
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  auto a = std::async(std::launch::async, [&] {
    return pool.Run(long_budget, [&](int) {
      released.wait();
      return grpc::Status::OK;
    });
  });
  AwaitState([&] { return pool.running() == 1; });
  bool ran = false;
  const grpc::Status s = pool.Run(spent_budget, [&](int) {
    ran = true;
    return grpc::Status::OK;
  });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_FALSE(ran);
  EXPECT_EQ(pool.queued(), 0);
  release.set_value();
  EXPECT_TRUE(a.get().ok());
}

TEST(PlanningPool, WorkThatThrowsIsAnInternalErrorAndThePoolGoesOn) {
  PlanningPool pool({1, 4, 1});
  grpc::ServerContext context;
  const CallBudget budget(context, seconds(60));
  const grpc::Status s =
      pool.Run(budget, [](int) -> grpc::Status { throw std::runtime_error("bad map"); });
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_NE(s.error_message().find("bad map"), std::string::npos);
  EXPECT_TRUE(pool.Run(budget, [](int) { return grpc::Status::OK; }).ok());
}

}  // namespace
}  // namespace sightline::server
