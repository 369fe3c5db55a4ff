#pragma once
// Runs learning jobs. Jobs are rows in the store: Learn queues one, and a
// worker thread of any server process sharing the store claims it under a
// lease, learns, and writes the model and the job's success in one
// transaction. A cancelled job, and every job on shutdown, stops inside
// whatever loop learning is in; on shutdown an unfinished job goes back in
// the queue, so it is resumed, never half written.

#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "core/scene_object.h"
#include "server/logger.h"
#include "server/model_cache.h"
#include "storage/model_store.h"

namespace sightline::server {

class JobRunner {
 public:
  struct Options {
    std::string worker_id;
    int threads = 1;            // jobs at once
    int selection_threads = 1;  // threads one topology selection evaluates with
    std::chrono::seconds lease{30};
    std::chrono::milliseconds poll{500};
    core::SymmetryTable symmetries;  // the server's object database
    // A job whose estimated peak is larger is refused before it loads its
    // demonstrations or starts a stage (core/learning_bounds.h); <= 0: none.
    double max_memory_bytes = 0.0;
    std::string memory_flag;  // named in the refusal
  };

  JobRunner(storage::ModelStore& store, ModelCache& cache, Logger& log, Options options);
  ~JobRunner();

  void Start();
  // Stops claiming and tells a running job to stop at its next step;
  // returns at once.
  void RequestStop();
  // RequestStop, waits for the running job to stop and puts it back in the
  // queue.
  void Stop();

  // A job was queued or changed here; wakes workers and watchers.
  void Notify();
  // Job `id` was cancelled here: if a worker of this process runs it, its
  // learning stops now (a job cancelled on another replica is seen within
  // a second).
  void Cancelled(const std::string& id);

  // Blocks until Notify() or `timeout`; returns the change counter, which
  // callers compare with the value they saw before.
  uint64_t WaitForChange(uint64_t seen, std::chrono::milliseconds timeout);
  uint64_t changes() const { return changes_.load(); }

  // What this process's workers did since it started (for /metrics).
  struct Counts {
    uint64_t succeeded = 0;
    uint64_t failed = 0;
    int running = 0;
  };
  Counts counts() const { return {succeeded_.load(), failed_.load(), running_.load()}; }

 private:
  void WorkerLoop();
  void Run(v1::Job job);
  bool Progress(v1::Job& job, const std::string& stage, double fraction,
                const std::string& message);
  void Fail(v1::Job& job, int code, const std::string& message);
  // Why the job's category is too large to load under the limit, if it is.
  std::optional<std::string> CheckLoading(const v1::Job& job);

  storage::ModelStore& store_;
  ModelCache& cache_;
  Logger& log_;
  Options options_;
  std::atomic<bool> stopping_{false};
  std::atomic<uint64_t> changes_{0};
  std::atomic<uint64_t> succeeded_{0};
  std::atomic<uint64_t> failed_{0};
  std::atomic<int> running_{0};
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::thread> workers_;
  std::mutex running_mutex_;
  std::map<std::string, std::stop_source> running_jobs_;  // by job id
};

}  // namespace sightline::server
