#include "server/server_options.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>

namespace sightline::server {
namespace {

const char* EnvOr(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

// CLI::Range lets NaN through (every comparison with it is false).
CLI::Validator FiniteRange(double min, double max) {
  return CLI::Validator(
      [min, max](const std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "not a number: " + text;
        if (!std::isfinite(value) || value < min || value > max) {
          return "Value " + text + " not in range [" + CLI::detail::to_string(min) + " - " +
                 CLI::detail::to_string(max) + "]";
        }
        return "";
      },
      "FLOAT in [" + CLI::detail::to_string(min) + " - " + CLI::detail::to_string(max) + "]");
}

template <typename Duration>
Duration FromSeconds(double seconds) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

int ServerOptions::DefaultThreads(int floor) {
  return std::max(floor, static_cast<int>(std::thread::hardware_concurrency()));
}

std::optional<int> ParseServerOptions(int argc, char** argv, ServerOptions& o) {
  CLI::App app{
      "sightlined: learns scene category models from demonstrations and recognizes scenes for "
      "robots"};
  o.listen = EnvOr("SIGHTLINE_LISTEN", o.listen.c_str());
  o.http_listen = EnvOr("SIGHTLINE_HTTP_LISTEN", o.http_listen.c_str());
  o.store_url = EnvOr("SIGHTLINE_STORE", o.store_url.c_str());
  o.tls = {EnvOr("SIGHTLINE_TLS_CERT", o.tls.cert.c_str()),
           EnvOr("SIGHTLINE_TLS_KEY", o.tls.key.c_str()),
           EnvOr("SIGHTLINE_TLS_CLIENT_CA", o.tls.client_ca.c_str())};
  // Durations are flags in (fractional) seconds.
  int session_timeout_s = static_cast<int>(o.session_timeout.count());
  int session_retention_s = static_cast<int>(o.session_retention.count());
  double grace_s = std::chrono::duration<double>(o.shutdown_grace).count();
  int lease_s = static_cast<int>(o.job_lease.count());
  double refresh_s = std::chrono::duration<double>(o.model_refresh).count();
  double token_cache_s = std::chrono::duration<double>(o.token_cache).count();
  int max_call_s = static_cast<int>(o.max_call.count());
  int stream_idle_s = static_cast<int>(o.stream_idle.count());
  int watch_idle_s = static_cast<int>(o.watch_idle.count());
  std::string log_format = o.log_format == Logger::Format::kJson ? "json" : "text";
  std::string auth = o.auth == ServerOptions::Auth::kOn    ? "on"
                     : o.auth == ServerOptions::Auth::kOff ? "off"
                                                           : "auto";

  app.add_option("--listen", o.listen,
                 "gRPC address host:port (env SIGHTLINE_LISTEN; port 0 picks a free one)");
  app.add_option("--http-listen", o.http_listen,
                 "HTTP/JSON, the web console at /, /metrics, /healthz and /readyz on host:port "
                 "(env SIGHTLINE_HTTP_LISTEN; empty: off; port 0 picks a free one); TLS as "
                 "--listen");
  app.add_option(
      "--store", o.store_url,
      "model store URL, e.g. sqlite:///var/lib/sightline/sightline.db (env SIGHTLINE_STORE)");
  app.add_option("--store-pool", o.store.pool_size,
                 "PostgreSQL connections this process keeps open")
      ->check(CLI::Range(1, 256));
  app.add_option(
         "--store-timeout", o.store.statement_timeout_ms,
         "milliseconds one PostgreSQL statement may run before it is cancelled (0: no limit)")
      ->check(CLI::Range(0, 3'600'000));
  app.add_option("--object-db", o.object_db,
                 "object database JSON: symmetry and surface normals of object types")
      ->check(CLI::ExistingFile);
  app.add_option("--threads", o.threads, "threads serving RPCs")->check(CLI::Range(1, 1024));
  app.add_option("--learn-workers", o.learn_workers, "threads running learning jobs")
      ->check(CLI::Range(1, 64));
  app.add_option("--learn-memory-mb", o.learn_memory_mb,
                 "a learning job whose estimated peak memory is larger is refused before it "
                 "starts (RESOURCE_EXHAUSTED); 0: no limit")
      ->check(CLI::Range(0, 16'777'216));
  app.add_option("--selection-threads", o.selection_threads,
                 "threads one topology selection (strategy OPTIMIZED) evaluates with; default: "
                 "all cores")
      ->check(CLI::Range(1, 256));
  app.add_option("--nbv-threads", o.nbv_threads,
                 "threads one next-best-view request rates candidate views with; default: all "
                 "cores")
      ->check(CLI::Range(1, 256));
  app.add_option("--plan-threads", o.plan_threads,
                 "next-best-view calls (NextView, NextBestView) planned at once, at a lower CPU "
                 "priority than other calls; default: all cores")
      ->check(CLI::Range(1, 256));
  app.add_option("--plan-queue", o.plan_queue,
                 "next-best-view calls that may wait for a planning thread; more are refused "
                 "with UNAVAILABLE")
      ->check(CLI::Range(0, 100'000));
  app.add_option("--session-timeout", session_timeout_s,
                 "seconds a search session may stay idle before it expires")
      ->check(CLI::Range(1, 30 * 24 * 3600));
  app.add_option("--session-retention", session_retention_s,
                 "seconds after its last change a search session (of any state) is deleted")
      ->check(CLI::Range(1, 365 * 24 * 3600));
  app.add_option("--job-lease", lease_s,
                 "seconds a learning job stays claimed without a sign of life; a job of a "
                 "crashed server is taken over after this")
      ->check(CLI::Range(2, 3600));
  app.add_option("--worker-id", o.worker_id, "this process's name in job leases");
  app.add_option("--shutdown-grace", grace_s, "seconds in-flight RPCs get to finish on SIGTERM")
      ->check(FiniteRange(0.0, 3600.0));
  app.add_option("--model-refresh", refresh_s,
                 "seconds between checks for model versions written elsewhere")
      ->check(FiniteRange(0.01, 3600.0));
  app.add_option("--max-message-mb", o.max_message_mb, "largest request accepted, MiB")
      ->check(CLI::Range(1, 1024));
  app.add_option("--log-format", log_format, "json | text")->check(CLI::IsMember({"json", "text"}));
  app.add_option("--tls-cert", o.tls.cert,
                 "PEM certificate chain of the gRPC port, with --tls-key; re-read on SIGHUP "
                 "(env SIGHTLINE_TLS_CERT)");
  app.add_option("--tls-key", o.tls.key,
                 "PEM private key of --tls-cert; re-read on SIGHUP (env SIGHTLINE_TLS_KEY)");
  app.add_option("--tls-client-ca", o.tls.client_ca,
                 "PEM CA certificates: clients must present a certificate signed by one (mTLS); "
                 "re-read on SIGHUP (env SIGHTLINE_TLS_CLIENT_CA)");
  app.add_flag("--plaintext", o.plaintext,
               "serve without TLS on a non-loopback --listen address (loopback needs no flag)");
  app.add_option("--auth", auth,
                 "on | off | auto: whether calls need a bearer token (auto: on unless --listen "
                 "and --http-listen are both loopback; env SIGHTLINE_AUTH)")
      ->check(CLI::IsMember({"on", "off", "auto"}))
      ->envname("SIGHTLINE_AUTH");
  app.add_option("--token-cache", token_cache_s,
                 "seconds a verified token is trusted before the store is read again: how long "
                 "a revocation through another replica takes to bite")
      ->check(FiniteRange(0.0, 3600.0));
  app.add_option("--rate-limit", o.rate.per_second,
                 "requests per second each token may make, on average (0: no limit; applies "
                 "with auth on)")
      ->check(FiniteRange(0.0, 1e9));
  app.add_option("--rate-burst", o.rate.burst,
                 "requests a token may make at once, above --rate-limit (default twice it)")
      ->check(FiniteRange(1.0, 1e9));
  app.add_option("--auth-failure-rate", o.auth_failures.per_second,
                 "failed authentications per second one client address may make, on average, "
                 "before its calls are refused (RESOURCE_EXHAUSTED) without a look at their token")
      ->check(FiniteRange(0.001, 1e9));
  app.add_option("--auth-failure-burst", o.auth_failures.burst,
                 "failed authentications one client address may make at once")
      ->check(FiniteRange(1.0, 1e9));
  app.add_option("--max-call-seconds", max_call_s,
                 "longest a call may run, whatever the client's deadline (WatchJob over gRPC "
                 "excepted: it lasts the job)")
      ->check(CLI::Range(1, 24 * 3600));
  app.add_option("--max-streams", o.max_streams,
                 "upload streams (UploadDemonstration) open at once, over both ports; more are "
                 "refused with RESOURCE_EXHAUSTED")
      ->check(CLI::Range(1, 100'000));
  app.add_option("--stream-idle-seconds", stream_idle_s,
                 "an upload stream that sends no message for this long is ended")
      ->check(CLI::Range(1, 3600));
  app.add_option("--min-free-disk-mb", o.min_free_disk_mb,
                 "/readyz says not ready while the disk of a SQLite store has less free (MiB); "
                 "0: not checked")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 30));
  app.add_option("--max-watches", o.max_watches,
                 "WatchJob streams open at once, over both ports; more are refused with "
                 "RESOURCE_EXHAUSTED")
      ->check(CLI::Range(1, 100'000));
  app.add_option("--watch-idle-seconds", watch_idle_s,
                 "a WatchJob stream whose job has not changed for this long is ended with "
                 "UNAVAILABLE, and the clients watch again")
      ->check(CLI::Range(1, 24 * 3600));
  app.add_option("--http-max-connections", o.http_max_connections,
                 "HTTP connections open at once; more are answered 503 and closed")
      ->check(CLI::Range(1, 100'000));
  app.add_option("--http-max-connections-per-client", o.http_max_connections_per_client,
                 "HTTP connections open at once from one client address")
      ->check(CLI::Range(1, 100'000));
  app.add_option("--http-allowed-hosts", o.http_allowed_hosts,
                 "with auth off, Host names the HTTP port answers besides IP addresses and "
                 "localhost (comma-separated; '*': any). Guards against DNS rebinding")
      ->delimiter(',');
  for (requests::Limit* limit : o.limits.Settable()) {
    app.add_option(std::string(limit->flag), limit->value,
                   "most " + std::string(limit->help) + " accepted")
        ->check(CLI::Range(1LL, 1LL << 40));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (app.count("--rate-burst") == 0) o.rate.burst = 2 * o.rate.per_second;
  o.session_timeout = std::chrono::seconds(session_timeout_s);
  o.session_retention = std::chrono::seconds(session_retention_s);
  o.shutdown_grace = FromSeconds<std::chrono::milliseconds>(grace_s);
  o.job_lease = std::chrono::seconds(lease_s);
  o.model_refresh = FromSeconds<std::chrono::milliseconds>(refresh_s);
  o.token_cache = FromSeconds<std::chrono::milliseconds>(token_cache_s);
  o.max_call = std::chrono::seconds(max_call_s);
  o.stream_idle = std::chrono::seconds(stream_idle_s);
  o.watch_idle = std::chrono::seconds(watch_idle_s);
  o.log_format = log_format == "json" ? Logger::Format::kJson : Logger::Format::kText;
  o.auth = auth == "on"    ? ServerOptions::Auth::kOn
           : auth == "off" ? ServerOptions::Auth::kOff
                           : ServerOptions::Auth::kAuto;
  return std::nullopt;
}

}  // namespace sightline::server
