#pragma once
// Next-best-view planning is the heaviest work a robot asks for (tens of
// milliseconds of CPU a call). It runs on a few threads of its own at a
// lower CPU priority: a burst of planning calls waits here in arrival
// order instead of sharing the cores with every other call, and the cheap
// calls robots make meanwhile (ReportDetections, Recognize) keep the cores
// they need.

#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "server/call_budget.h"

namespace sightline::server {

class PlanningPool {
 public:
  struct Options {
    int threads = 1;      // calls planned at once
    int max_queued = 1;   // calls waiting beyond those; more are refused
    int nbv_threads = 1;  // for one call when no other waits
  };

  explicit PlanningPool(Options options);
  ~PlanningPool();  // after every caller of Run has returned
  PlanningPool(const PlanningPool&) = delete;
  PlanningPool& operator=(const PlanningPool&) = delete;

  // Runs work(threads) on a planning thread and returns its status; threads
  // is what the work may use itself: nbv_threads when no other call waits
  // or plans, else 1 (the pool's threads already use the cores). Refused
  // with UNAVAILABLE naming --plan-queue when max_queued calls wait
  // already; a call whose budget ends while it waits returns the budget's
  // status without running. Work that has started runs to its end.
  grpc::Status Run(const CallBudget& budget, const std::function<grpc::Status(int)>& work);

  int running() const;
  int queued() const;
  long long refused() const;

 private:
  struct Job;
  void Serve();

  const Options options_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::shared_ptr<Job>> queue_;
  int running_ = 0;
  long long refused_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace sightline::server
