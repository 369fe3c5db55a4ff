#include "storage/postgres/pool.h"

#include <algorithm>
#include <utility>

namespace sightline::storage::postgres {

Pool::Lease::~Lease() {
  if (conn_ != nullptr) pool_->Return(std::move(conn_));
}

Pool::Pool(std::string conninfo, PoolOptions options)
    : conninfo_(std::move(conninfo)), options_(options) {}

StatusOr<Pool::Lease> Pool::Acquire() {
  const auto deadline = std::chrono::steady_clock::now() + options_.acquire_timeout;
  std::unique_lock lock(mu_);
  while (true) {
    if (!idle_.empty()) {
      std::unique_ptr<Connection> conn = std::move(idle_.back());
      idle_.pop_back();
      if (conn->Alive()) return Lease(*this, std::move(conn));
      --open_;
      continue;
    }
    if (open_ < options_.size) break;
    if (returned_.wait_until(lock, deadline) == std::cv_status::timeout && idle_.empty() &&
        open_ >= options_.size) {
      return Status(Code::kUnavailable, "postgresql: all " + std::to_string(options_.size) +
                                            " connections busy for " +
                                            std::to_string(options_.acquire_timeout.count()) +
                                            " ms (raise --store-pool)");
    }
  }
  const auto now = std::chrono::steady_clock::now();
  if (now < next_attempt_) return Status(Code::kUnavailable, last_error_ + " (retrying)");
  ++open_;
  lock.unlock();
  StatusOr<std::unique_ptr<Connection>> opened =
      Connection::Open(conninfo_, options_.statement_timeout_ms);
  lock.lock();
  if (!opened.ok()) {
    --open_;
    BackOff(opened.status().message());
    returned_.notify_one();
    return opened.status();
  }
  backoff_ = std::chrono::milliseconds(0);
  next_attempt_ = {};
  return Lease(*this, std::move(*opened));
}

void Pool::BackOff(const std::string& error) {
  backoff_ = std::clamp(backoff_ * 2, options_.min_backoff, options_.max_backoff);
  next_attempt_ = std::chrono::steady_clock::now() + backoff_;
  last_error_ = error;
}

void Pool::Return(std::unique_ptr<Connection> conn) {
  std::lock_guard lock(mu_);
  // A connection left inside a transaction (an error path that skipped the
  // rollback) or cut off is not handed out again.
  if (conn->Healthy() && !conn->InTransaction()) {
    idle_.push_back(std::move(conn));
  } else {
    --open_;
  }
  // A server that did not answer one connection would not answer the idle
  // ones either: they go, and callers fail fast until a new one is tried.
  if (conn != nullptr && conn->TimedOut()) {
    open_ -= static_cast<int>(idle_.size());
    idle_.clear();
    BackOff("postgresql: the database did not answer in time");
  }
  returned_.notify_one();
}

}  // namespace sightline::storage::postgres
