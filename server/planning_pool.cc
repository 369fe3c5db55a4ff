#include "server/planning_pool.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <string>

namespace sightline::server {
namespace {

// Nice 5 weighs a third of nice 0 in Linux's scheduler: a planning thread
// yields the core to a waiting Recognize almost at once, yet runs at full
// speed when nothing else does.
constexpr int kPlanningNice = 5;
// How often a waiting call looks whether its client gave up.
constexpr std::chrono::milliseconds kBudgetPoll{20};

}  // namespace

struct PlanningPool::Job {
  const std::function<grpc::Status(int)>* work;
  enum class State { kQueued, kRunning, kDone } state = State::kQueued;
  grpc::Status result;
  std::condition_variable done;
};

PlanningPool::PlanningPool(Options options) : options_(options) {
  for (int i = 0; i < std::max(1, options_.threads); ++i)
    threads_.emplace_back([this] { Serve(); });
}

PlanningPool::~PlanningPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  for (std::thread& thread : threads_) thread.join();
}

grpc::Status PlanningPool::Run(const CallBudget& budget,
                               const std::function<grpc::Status(int)>& work) {
  auto job = std::make_shared<Job>();
  job->work = &work;
  std::unique_lock lock(mutex_);
  // Queued jobs an idle thread is about to take do not wait.
  const int idle = static_cast<int>(threads_.size()) - running_;
  if (static_cast<int>(queue_.size()) >= idle + options_.max_queued) {
    ++refused_;
    // UNAVAILABLE: a passing overload, to be retried after a pause.
    return {grpc::StatusCode::UNAVAILABLE,
            "the server is planning views for " + std::to_string(running_) + " calls and " +
                std::to_string(queue_.size()) +
                " more wait (--plan-threads, --plan-queue); retry shortly"};
  }
  queue_.push_back(job);
  ready_.notify_one();
  while (job->state != Job::State::kDone) {
    job->done.wait_for(lock, kBudgetPoll);
    if (job->state != Job::State::kQueued) continue;
    if (grpc::Status s = budget.Check(); !s.ok()) {
      queue_.erase(std::find(queue_.begin(), queue_.end(), job));
      return s;
    }
  }
  return job->result;
}

void PlanningPool::Serve() {
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), kPlanningNice);
  std::unique_lock lock(mutex_);
  while (true) {
    ready_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;
    std::shared_ptr<Job> job = std::move(queue_.front());
    queue_.pop_front();
    job->state = Job::State::kRunning;
    ++running_;
    const int threads = queue_.empty() && running_ == 1 ? options_.nbv_threads : 1;
    lock.unlock();
    grpc::Status result;
    try {
      result = (*job->work)(threads);
    } catch (const std::exception& e) {
      result = {grpc::StatusCode::INTERNAL, std::string("planning failed: ") + e.what()};
    }
    lock.lock();
    --running_;
    job->result = std::move(result);
    job->state = Job::State::kDone;
    job->done.notify_all();
  }
}

int PlanningPool::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

int PlanningPool::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(queue_.size());
}

long long PlanningPool::refused() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

}  // namespace sightline::server
