#pragma once
// Everything sightlined can be told, with its default: a plain struct that
// ParseServerOptions fills from flags and environment, and that tests fill
// directly to run a server in their own process (server/sightlined.h).

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "requests/validation.h"
#include "server/logger.h"
#include "server/rate_limiter.h"
#include "server/tls_credentials.h"
#include "storage/model_store.h"

namespace sightline::server {

struct ServerOptions {
  enum class Auth { kOn, kOff, kAuto };

  // gRPC on host:port; port 0 picks a free one (Sightlined::port() tells).
  std::string listen = "127.0.0.1:50051";
  // HTTP/JSON, /metrics, /healthz and /readyz on host:port; empty: off.
  std::string http_listen;
  std::string store_url = "sqlite://sightline.db";
  storage::StoreOptions store;
  // Object database JSON (symmetries and normals of object types); empty: none.
  std::string object_db;
  Logger::Format log_format = Logger::Format::kJson;
  // This process's name in job leases; empty: "<host>-<pid>".
  std::string worker_id;
  int threads = DefaultThreads(2);  // gRPC polling threads
  int learn_workers = 1;            // learning jobs at once
  // A learning job's estimated peak memory (core/learning_bounds.h) beyond
  // which it is refused before it starts; 0: no limit.
  int learn_memory_mb = 2048;
  int selection_threads = DefaultThreads(1);  // per topology selection
  int nbv_threads = DefaultThreads(1);        // per next-best-view request
  // Next-best-view calls (NextView, NextBestView) planned at once, and how
  // many more may wait for a planning thread before calls are refused.
  int plan_threads = DefaultThreads(1);
  int plan_queue = 256;
  // A search session idle this long expires; one unchanged for the
  // retention is deleted.
  std::chrono::seconds session_timeout{1800};
  std::chrono::seconds session_retention{7 * 24 * 3600};
  std::chrono::milliseconds shutdown_grace{10'000};  // for in-flight RPCs and a running job
  // A claimed job without a sign of life this long is taken over.
  std::chrono::seconds job_lease{30};
  std::chrono::milliseconds model_refresh{1000};  // polls for models written elsewhere
  int max_message_mb = 64;                        // largest request accepted
  TlsFiles tls;                                   // empty: no TLS
  bool plaintext = false;                         // allows serving without TLS off loopback
  Auth auth = Auth::kAuto;                        // kAuto: on unless both listeners are loopback
  // How long a verified token is trusted before the store is read again.
  std::chrono::milliseconds token_cache{1000};
  RateLimiter::Options rate{200, 400};  // per token, with auth on
  // Failed authentications per client address, with auth on: a burst of
  // 20, then one a second.
  RateLimiter::Options auth_failures{1, 20};
  std::chrono::seconds max_call{300};  // the longest any call may run
  // Streaming calls (UploadDemonstration, WatchJob) open at once, over
  // both ports: each holds a thread while it lasts.
  int max_streams = 64;
  // An upload stream that sends nothing for this long is ended.
  std::chrono::seconds stream_idle{30};
  // WatchJob streams open at once (apart from --max-streams: a robot may
  // watch a job for as long as it runs), and how long one lasts without a
  // change of its job before the client is told to watch again.
  int max_watches = 256;
  // /readyz says not ready while a SQLite store's disk has less free.
  int64_t min_free_disk_mb = 100;
  std::chrono::seconds watch_idle{300};
  // HTTP connections open at once, in all and from one client address.
  int http_max_connections = 256;
  int http_max_connections_per_client = 32;
  // With auth off, Host names the HTTP port answers besides IP addresses
  // and localhost ("*": any).
  std::vector<std::string> http_allowed_hosts;
  requests::Limits limits;

  // max(floor, the machine's cores).
  static int DefaultThreads(int floor);
};

// Fills `options` from the command line and the SIGHTLINE_* environment
// (flags win). Returns the process's exit code when it should end at once:
// 0 after --help, CLI11's non-zero code (message printed) for a flag it
// cannot take.
std::optional<int> ParseServerOptions(int argc, char** argv, ServerOptions& options);

}  // namespace sightline::server
