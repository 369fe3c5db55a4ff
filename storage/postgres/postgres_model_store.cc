#include "storage/postgres/postgres_model_store.h"

#include <poll.h>

#include "storage/postgres/migrations.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

constexpr const char* kModelsChannel = "sightline_models";

}  // namespace

StatusOr<std::unique_ptr<ModelStore>> PostgresModelStore::Open(const std::string& conninfo,
                                                               PoolOptions options) {
  std::unique_ptr<PostgresModelStore> store(new PostgresModelStore(conninfo, options));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, store->pool_.Acquire());
  SIGHTLINE_RETURN_IF_ERROR(Migrate(*db));
  return std::unique_ptr<ModelStore>(std::move(store));
}

StatusOr<bool> PostgresModelStore::WaitForModelChange(std::chrono::milliseconds timeout) {
  std::lock_guard lock(listener_mu_);
  if (listener_ == nullptr || !listener_->Healthy()) {
    listener_.reset();
    // Under the statements' deadline too: a hung database must not hold the
    // caller (the server's model watch, which also probes the store).
    SIGHTLINE_ASSIGN_OR_RETURN(listener_,
                               Connection::Open(conninfo_, pool_.options().statement_timeout_ms));
    SIGHTLINE_RETURN_IF_ERROR(listener_->ExecScript(std::string("LISTEN ") + kModelsChannel));
    // Whatever happened while nobody listened is unknown: say "changed".
    return true;
  }
  PGconn* conn = listener_->raw();
  auto drain = [&] {
    bool any = false;
    while (PGnotify* notify = PQnotifies(conn)) {
      any = true;
      PQfreemem(notify);
    }
    return any;
  };
  if (drain()) return true;
  pollfd fd{.fd = PQsocket(conn), .events = POLLIN, .revents = 0};
  const int ready = poll(&fd, 1, static_cast<int>(timeout.count()));
  if (ready < 0) return false;  // EINTR: the caller waits again
  if (ready > 0 && PQconsumeInput(conn) == 0) {
    listener_.reset();
    return Status(Code::kUnavailable, "postgresql: notification connection lost");
  }
  return drain();
}

}  // namespace sightline::storage::postgres
