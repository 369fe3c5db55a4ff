#pragma once
// The whole server as one object: store, caches, learning-job runner, the
// gRPC services and both listeners, wired from ServerOptions. sightlined's
// main parses flags, builds one, starts it and waits for a signal; tests
// run one in their own process the same way.

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "core/next_best_view/prediction_cloud.h"
#include "core/scene_object.h"
#include "server/logger.h"
#include "server/server_options.h"
#include "server/store_health.h"

namespace grpc {
class Server;
}

namespace sightline::server {

class HttpGateway;
class ServiceSet;

class Sightlined {
 public:
  // Why Start failed, as the process's exit code (docs/operations.md); the
  // reason is logged (startup.* events).
  enum class StartError {
    kNone = 0,
    kInvalidConfig = 2,     // TLS files or flags, object database, plaintext off loopback
    kStoreUnavailable = 3,  // the store cannot be opened or migrated
    kListenFailed = 4,      // a port cannot be bound
  };

  // Nothing starts before Start(); `log` must outlive the server.
  Sightlined(ServerOptions options, Logger& log);
  // Shuts down at once (no grace) if still serving.
  ~Sightlined();
  Sightlined(const Sightlined&) = delete;
  Sightlined& operator=(const Sightlined&) = delete;

  // Checks TLS, reads the object database, opens the store, starts both
  // listeners and the job workers, and logs startup.serving. Call once.
  StartError Start();

  // The bound ports (after a successful Start); http_port() is 0 without
  // an HTTP listener.
  int port() const { return port_; }
  int http_port() const { return http_port_; }
  bool auth() const { return auth_; }

  // Re-reads the TLS files (SIGHUP); logs the outcome, keeps the old ones
  // on failure.
  void ReloadTls();

  // Stops taking calls, lets in-flight ones and a running learning job go
  // on until `deadline`, puts an unfinished job back in the queue and
  // returns when everything has stopped (logs shutdown.done). Idempotent.
  void Shutdown(std::chrono::system_clock::time_point deadline);

 private:
  StartError CheckTls();
  StartError LoadObjectDatabase();
  void WatchModels();
  // Asks the store whether it answers (and, for SQLite, looks at its disk)
  // for /readyz.
  void ProbeStore();

  ServerOptions options_;
  Logger& log_;
  bool auth_ = false;
  bool loopback_ = false;
  core::SymmetryTable symmetries_;
  core::NormalTable normals_;
  std::unique_ptr<ServerTls> tls_;
  std::unique_ptr<ServiceSet> services_;  // store, caches, jobs, services
  std::unique_ptr<grpc::Server> grpc_;
  std::unique_ptr<HttpGateway> http_;
  std::atomic<bool> shutting_down_{false};
  std::atomic<bool> models_loaded_{false};
  bool serving_ = false;
  std::thread model_watch_;  // also probes the store
  StoreHealth store_health_;
  int port_ = 0;
  int http_port_ = 0;
};

}  // namespace sightline::server
