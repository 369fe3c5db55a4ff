#include "core/parallel_for.h"

#include <deque>
#include <thread>
#include <vector>

namespace sightline::core::detail {
namespace {

class Helpers {
 public:
  static Helpers& Instance() {
    static Helpers helpers;
    return helpers;
  }

  void Post(std::function<void()> task, int helpers) {
    std::lock_guard lock(mutex_);
    while (static_cast<int>(threads_.size()) < helpers) threads_.emplace_back([this] { Serve(); });
    tasks_.push_back(std::move(task));
    ready_.notify_one();
  }

  ~Helpers() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    ready_.notify_all();
    for (std::thread& thread : threads_) thread.join();
  }

 private:
  void Serve() {
    while (true) {
      std::function<void()> task;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
        if (tasks_.empty()) return;
        task = std::move(tasks_.front());
        tasks_.pop_front();
      }
      task();
    }
  }

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> tasks_;
  std::vector<std::thread> threads_;
  bool stopping_ = false;
};

}  // namespace

void PostToHelper(std::function<void()> task, int helpers) {
  Helpers::Instance().Post(std::move(task), helpers);
}

}  // namespace sightline::core::detail
