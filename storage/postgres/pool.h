#pragma once
// A fixed-size pool of connections to one PostgreSQL database. Connections
// are opened on demand and dropped when they break, so a database restart
// costs the requests in flight, not the process. While the database is
// unreachable, or after it did not answer a statement in time (hung), callers
// fail fast with UNAVAILABLE: a new connection is tried at most once per
// backoff interval (doubling up to a cap), not per request.

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "storage/postgres/connection.h"
#include "storage/status.h"

namespace sightline::storage::postgres {

struct PoolOptions {
  int size = 4;
  int statement_timeout_ms = 30'000;
  // How long a caller waits for a busy pool before UNAVAILABLE.
  std::chrono::milliseconds acquire_timeout{10'000};
  std::chrono::milliseconds min_backoff{100};
  std::chrono::milliseconds max_backoff{5'000};
};

class Pool {
 public:
  // A connection borrowed from the pool, returned when this goes away
  // (dropped instead if it broke meanwhile).
  class Lease {
   public:
    Lease(Pool& pool, std::unique_ptr<Connection> conn) : pool_(&pool), conn_(std::move(conn)) {}
    Lease(Lease&& other) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    Lease(const Lease&) = delete;
    ~Lease();
    Connection& operator*() const { return *conn_; }
    Connection* operator->() const { return conn_.get(); }

   private:
    Pool* pool_;
    std::unique_ptr<Connection> conn_;
  };

  Pool(std::string conninfo, PoolOptions options);

  // A healthy connection, opening one if none is idle and the pool has room.
  StatusOr<Lease> Acquire();

  const PoolOptions& options() const { return options_; }

 private:
  void Return(std::unique_ptr<Connection> conn);
  // The next connection is tried only after a (doubling) pause; callers
  // meanwhile fail with `error`. Needs mu_.
  void BackOff(const std::string& error);

  const std::string conninfo_;
  const PoolOptions options_;
  std::mutex mu_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<Connection>> idle_;  // guarded by mu_
  int open_ = 0;                                   // idle + lent out + being opened
  std::chrono::steady_clock::time_point next_attempt_{};
  std::chrono::milliseconds backoff_{0};
  std::string last_error_;
};

}  // namespace sightline::storage::postgres
