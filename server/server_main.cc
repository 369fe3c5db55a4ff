// sightlined: the Sightline scene-understanding server.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "formats/demonstration_file.h"
#include "server/environment_cache.h"
#include "server/http_gateway.h"
#include "server/https_identity.h"
#include "server/job_runner.h"
#include "server/logger.h"
#include "server/metered_model_store.h"
#include "server/metrics.h"
#include "server/model_cache.h"
#include "server/rpc_metrics.h"
#include "server/services.h"
#include "server/tls_credentials.h"
#include "storage/model_store.h"

namespace {

using sightline::server::Logger;

std::string DefaultWorkerId() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + "-" + std::to_string(getpid());
}

// Prepared occupancy maps kept in memory (a 25M-cell map takes ~125 MB).
constexpr size_t kCachedEnvironments = 8;

const char* EnvOr(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

// What /metrics reads from other parts when it is scraped.
void AddMetricCallbacks(sightline::server::Metrics& metrics,
                        const sightline::server::ModelCache& cache,
                        const sightline::server::JobRunner& jobs) {
  using Samples = sightline::server::Metrics::Samples;
  metrics.AddCallback("sightline_model_cache_models", "Model versions loaded for recognition.",
                      "gauge", [&cache] {
                        return Samples{{"", double(cache.size())}};
                      });
  metrics.AddCallback("sightline_jobs_running", "Learning jobs this process runs now.", "gauge",
                      [&jobs] {
                        return Samples{{"", double(jobs.counts().running)}};
                      });
  metrics.AddCallback("sightline_jobs_finished_total",
                      "Learning jobs this process finished, by outcome.", "counter", [&jobs] {
                        const auto counts = jobs.counts();
                        return Samples{{"outcome=\"succeeded\"", double(counts.succeeded)},
                                       {"outcome=\"failed\"", double(counts.failed)}};
                      });
}

int Serve(int argc, char** argv) {
  CLI::App app{
      "sightlined: learns scene category models from demonstrations and recognizes scenes for "
      "robots"};
  std::string listen = EnvOr("SIGHTLINE_LISTEN", "127.0.0.1:50051");
  std::string http_listen = EnvOr("SIGHTLINE_HTTP_LISTEN", "");
  std::string store_url = EnvOr("SIGHTLINE_STORE", "sqlite://sightline.db");
  std::string object_db;
  std::string log_format = "json";
  std::string worker_id = DefaultWorkerId();
  int threads = static_cast<int>(std::max(2u, std::thread::hardware_concurrency()));
  int learn_workers = 1;
  int selection_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int nbv_threads = selection_threads;
  int session_timeout_s = 1800;
  int session_retention_s = 7 * 24 * 3600;
  double grace_s = 10.0;
  int lease_s = 30;
  double refresh_s = 1.0;
  int max_message_mb = 64;
  sightline::storage::StoreOptions store_options;
  sightline::server::TlsFiles tls_files{EnvOr("SIGHTLINE_TLS_CERT", ""),
                                        EnvOr("SIGHTLINE_TLS_KEY", ""),
                                        EnvOr("SIGHTLINE_TLS_CLIENT_CA", "")};
  bool plaintext = false;
  app.add_option("--listen", listen,
                 "gRPC address host:port (env SIGHTLINE_LISTEN; port 0 picks a free one)");
  app.add_option("--http-listen", http_listen,
                 "HTTP/JSON, /metrics, /healthz and /readyz on host:port (env "
                 "SIGHTLINE_HTTP_LISTEN; empty: off; port 0 picks a free one); TLS as --listen");
  app.add_option(
      "--store", store_url,
      "model store URL, e.g. sqlite:///var/lib/sightline/sightline.db (env SIGHTLINE_STORE)");
  app.add_option("--store-pool", store_options.pool_size,
                 "PostgreSQL connections this process keeps open")
      ->check(CLI::Range(1, 256));
  app.add_option(
         "--store-timeout", store_options.statement_timeout_ms,
         "milliseconds one PostgreSQL statement may run before it is cancelled (0: no limit)")
      ->check(CLI::Range(0, 3'600'000));
  app.add_option("--object-db", object_db,
                 "object database JSON: symmetry and surface normals of object types")
      ->check(CLI::ExistingFile);
  app.add_option("--threads", threads, "threads serving RPCs")->check(CLI::Range(1, 1024));
  app.add_option("--learn-workers", learn_workers, "threads running learning jobs")
      ->check(CLI::Range(1, 64));
  app.add_option("--selection-threads", selection_threads,
                 "threads one topology selection (strategy OPTIMIZED) evaluates with; default: "
                 "all cores")
      ->check(CLI::Range(1, 256));
  app.add_option("--nbv-threads", nbv_threads,
                 "threads one next-best-view request rates candidate views with; default: all "
                 "cores")
      ->check(CLI::Range(1, 256));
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
  app.add_option("--worker-id", worker_id, "this process's name in job leases");
  app.add_option("--shutdown-grace", grace_s, "seconds in-flight RPCs get to finish on SIGTERM");
  app.add_option("--model-refresh", refresh_s,
                 "seconds between checks for model versions written elsewhere");
  app.add_option("--max-message-mb", max_message_mb, "largest request accepted, MiB")
      ->check(CLI::Range(1, 1024));
  app.add_option("--log-format", log_format, "json | text")->check(CLI::IsMember({"json", "text"}));
  app.add_option("--tls-cert", tls_files.cert,
                 "PEM certificate chain of the gRPC port, with --tls-key; re-read on SIGHUP "
                 "(env SIGHTLINE_TLS_CERT)");
  app.add_option("--tls-key", tls_files.key,
                 "PEM private key of --tls-cert; re-read on SIGHUP (env SIGHTLINE_TLS_KEY)");
  app.add_option("--tls-client-ca", tls_files.client_ca,
                 "PEM CA certificates: clients must present a certificate signed by one (mTLS); "
                 "re-read on SIGHUP (env SIGHTLINE_TLS_CLIENT_CA)");
  app.add_flag("--plaintext", plaintext,
               "serve without TLS on a non-loopback --listen address (loopback needs no flag)");
  std::string auth_mode = "auto";
  app.add_option("--auth", auth_mode,
                 "on | off | auto: whether calls need a bearer token (auto: on unless --listen "
                 "and --http-listen are both loopback; env SIGHTLINE_AUTH)")
      ->check(CLI::IsMember({"on", "off", "auto"}))
      ->envname("SIGHTLINE_AUTH");
  double token_cache_s = 1;
  app.add_option("--token-cache", token_cache_s,
                 "seconds a verified token is trusted before the store is read again: how long "
                 "a revocation through another replica takes to bite")
      ->check(CLI::Range(0.0, 3600.0));
  sightline::server::RateLimiter::Options rate{200, 400};
  app.add_option("--rate-limit", rate.per_second,
                 "requests per second each token may make, on average (0: no limit; applies "
                 "with auth on)")
      ->check(CLI::Range(0.0, 1e9));
  app.add_option("--rate-burst", rate.burst,
                 "requests a token may make at once, above --rate-limit (default twice it)")
      ->check(CLI::Range(1.0, 1e9));
  int max_call_s = 300;
  app.add_option("--max-call-seconds", max_call_s,
                 "longest a call may run, whatever the client's deadline (WatchJob over gRPC "
                 "excepted: it lasts the job)")
      ->check(CLI::Range(1, 24 * 3600));
  sightline::server::Limits limits;
  for (sightline::server::Limit* limit : limits.Settable()) {
    app.add_option(std::string(limit->flag), limit->value,
                   "most " + std::string(limit->help) + " accepted")
        ->check(CLI::Range(1LL, 1LL << 40));
  }
  CLI11_PARSE(app, argc, argv);
  if (app.count("--rate-burst") == 0) rate.burst = 2 * rate.per_second;

  Logger log(log_format == "json" ? Logger::Format::kJson : Logger::Format::kText);

  // TLS is checked before anything else starts, so a bad file ends the
  // process with a message naming it instead of a gRPC abort later.
  std::unique_ptr<sightline::server::ServerTls> tls;
  const bool loopback =
      sightline::server::IsLoopbackListenAddress(listen) &&
      (http_listen.empty() || sightline::server::IsLoopbackListenAddress(http_listen));
  const bool auth = auth_mode == "on" || (auth_mode == "auto" && !loopback);
  {
    std::string invalid;
    if (tls_files.cert.empty() != tls_files.key.empty())
      invalid =
          tls_files.cert.empty() ? "--tls-key needs --tls-cert" : "--tls-cert needs --tls-key";
    else if (!tls_files.client_ca.empty() && tls_files.cert.empty())
      invalid = "--tls-client-ca needs --tls-cert and --tls-key";
    else if (plaintext && !tls_files.cert.empty())
      invalid = "--plaintext contradicts --tls-cert";
    if (invalid.empty() && !tls_files.cert.empty()) {
      try {
        tls = std::make_unique<sightline::server::ServerTls>(tls_files);
      } catch (const sightline::server::TlsFileError& e) {
        invalid = e.what();
      }
    }
    if (!invalid.empty()) {
      log.Error("startup.tls_invalid", {{"error", invalid}});
      return 2;
    }
    if (!tls && !plaintext && !loopback) {
      log.Error("startup.plaintext_refused",
                {{"listen", listen},
                 {"http_listen", http_listen},
                 {"error",
                  "refusing to serve without TLS on a non-loopback address: pass --tls-cert and "
                  "--tls-key, or --plaintext"}});
      return 2;
    }
  }
  const char* tls_mode = !tls ? "off" : tls->requires_client_cert() ? "mtls" : "tls";

  // Recognition allocates a few MiB of scratch per call; by default glibc maps
  // and unmaps such blocks every time, and the page faults cost more than the
  // recognition itself (bench/RESULTS.md). Keep freed memory for reuse.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // With that, every malloc arena keeps its peak, and glibc gives each busy
  // thread its own (up to 8 per core): under a soak the resident memory
  // climbed for minutes, though nothing leaked (bench/RESULTS.md, "Soak").
  // Two arenas keep it flat at the same Recognize throughput.
  mallopt(M_ARENA_MAX, 2);

  // A client that hangs up while an HTTPS answer is written makes OpenSSL's
  // write() raise SIGPIPE, which would end the process; the write fails instead.
  std::signal(SIGPIPE, SIG_IGN);

  // Signals are taken by one thread with sigwait, never in a handler.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  sightline::core::SymmetryTable symmetries;
  sightline::core::NormalTable normals;
  if (!object_db.empty()) {
    std::ifstream in(object_db);
    std::stringstream text;
    text << in.rdbuf();
    try {
      google::protobuf::RepeatedPtrField<sightline::v1::ObjectType> types;
      for (auto& type : sightline::formats::ParseObjectDatabaseJson(text.str()))
        *types.Add() = type;
      sightline::convert::MergeSymmetries(types, symmetries);
      sightline::convert::MergeNormals(types, normals);
    } catch (const sightline::formats::FormatError& e) {
      log.Error("startup.object_db_invalid", {{"file", object_db}, {"error", e.what()}});
      return 2;
    }
  }

  const std::string shown_store = sightline::storage::RedactedStoreUrl(store_url);
  auto opened = sightline::storage::OpenModelStore(store_url, store_options);
  if (!opened.ok()) {
    log.Error("startup.store_unavailable",
              {{"store", shown_store}, {"error", opened.status().message()}});
    return 3;
  }
  std::unique_ptr<sightline::storage::ModelStore> store = std::move(*opened);
  sightline::server::Metrics metrics;
  sightline::server::MeteredModelStore metered_store(*store, metrics);
  sightline::server::ModelCache cache(
      metered_store, std::chrono::milliseconds(static_cast<int>(refresh_s * 1000)));
  sightline::server::JobRunner jobs(
      metered_store, cache, log,
      {worker_id, learn_workers, selection_threads, std::chrono::seconds(lease_s),
       std::chrono::milliseconds(500), symmetries});
  std::atomic<bool> shutting_down{false};
  sightline::server::EnvironmentCache environment_cache(metered_store, kCachedEnvironments);
  sightline::server::AccessControl access(
      metered_store,
      {auth, std::chrono::milliseconds(static_cast<int64_t>(token_cache_s * 1000)), rate});
  sightline::server::ServiceContext context{metered_store,
                                            access,
                                            cache,
                                            jobs,
                                            log,
                                            limits,
                                            shutting_down,
                                            environment_cache,
                                            symmetries,
                                            normals,
                                            nbv_threads,
                                            std::chrono::seconds(session_timeout_s),
                                            std::chrono::seconds(session_retention_s)};
  context.max_call = std::chrono::seconds(max_call_s);
  sightline::server::DemonstrationService demonstrations(context);
  sightline::server::ModelService models(context);
  sightline::server::RecognitionService recognition(context);
  sightline::server::EnvironmentService environments(context);
  sightline::server::SearchService search(context);
  sightline::server::AdminService admin(context);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(listen, tls ? tls->GrpcCredentials() : grpc::InsecureServerCredentials(),
                           &port);
  builder.SetMaxReceiveMessageSize(max_message_mb * 1024 * 1024);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, threads);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<sightline::server::RpcMetricsFactory>(metrics));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  // No thread quota: the sync server refuses any call that finds the quota
  // used up (RESOURCE_EXHAUSTED "Server Threadpool Exhausted"), and every open
  // WatchJob stream holds a thread for the whole job, so a cap of threads + 2
  // let a few `sightline learn` watchers lock robots out of Recognize.
  for (grpc::Service* service : std::initializer_list<grpc::Service*>{
           &demonstrations, &models, &recognition, &environments, &search, &admin}) {
    builder.RegisterService(service);
  }
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    log.Error("startup.listen_failed", {{"listen", listen}});
    return 4;
  }
  AddMetricCallbacks(metrics, cache, jobs);

  std::unique_ptr<sightline::server::HttpGateway> http;
  int http_port = 0;
  if (!http_listen.empty()) {
    grpc::ChannelArguments arguments;
    arguments.SetMaxReceiveMessageSize(-1);
    arguments.SetMaxSendMessageSize(-1);
    // Ready: not shutting down and the store answers.
    auto ready = [&] {
      return !shutting_down &&
             store->LatestModelVersions(sightline::storage::kDefaultNamespace).ok();
    };
    http = std::make_unique<sightline::server::HttpGateway>(
        server->InProcessChannel(arguments), metrics, ready,
        sightline::server::HttpGateway::Options{
            http_listen, threads, static_cast<size_t>(max_message_mb) << 20,
            std::chrono::seconds(max_call_s),
            tls ? sightline::server::HttpsContextSetup(*tls) : nullptr});
    std::string error;
    http_port = http->Start(error);
    if (http_port == 0) {
      log.Error("startup.http_listen_failed", {{"http_listen", http_listen}, {"error", error}});
      return 4;
    }
  }
  jobs.Start();
  server->GetHealthCheckService()->SetServingStatus(true);
  const std::string host = listen.substr(0, listen.rfind(':'));
  log.Info("startup.serving", {{"listen", host + ":" + std::to_string(port)},
                               {"port", port},
                               {"store", shown_store},
                               {"worker", worker_id},
                               {"threads", threads},
                               {"tls", tls_mode},
                               {"auth", auth ? "on" : "off"},
                               {"http_port", http_port}});
  if (!auth && !loopback) {
    log.Warn("startup.auth_off", {{"error",
                                   "--auth off on a non-loopback address: anyone who "
                                   "reaches the port may read and change every model"}});
  }

  // Model versions written by other replicas reach this one's cache as soon
  // as the store tells (PostgreSQL NOTIFY); --model-refresh polls besides.
  std::thread model_watch([&] {
    bool watching = true;
    while (!shutting_down) {
      auto changed = store->WaitForModelChange(std::chrono::milliseconds(500));
      if (!changed.ok()) {
        if (watching) log.Warn("store.watch_failed", {{"error", changed.status().message()}});
        watching = false;
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        continue;
      }
      watching = true;
      if (*changed) cache.Changed();
    }
  });

  // SIGHUP re-reads the TLS files; SIGTERM or SIGINT end the process.
  int signal = 0;
  while (sigwait(&signals, &signal) == 0 && signal == SIGHUP) {
    if (!tls) {
      log.Info("tls.reload_skipped", {{"reason", "TLS is off"}});
      continue;
    }
    try {
      tls->Reload();
      log.Info(
          "tls.reloaded",
          {{"cert", tls_files.cert}, {"key", tls_files.key}, {"client_ca", tls_files.client_ca}});
    } catch (const sightline::server::TlsFileError& e) {
      log.Error("tls.reload_failed", {{"error", e.what()}});
    }
  }
  log.Info("shutdown.begin", {{"signal", signal == SIGTERM ? "SIGTERM" : "SIGINT"}});
  shutting_down = true;
  server->GetHealthCheckService()->SetServingStatus(false);
  jobs.Notify();
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<int>(grace_s * 1000));
  // A running job gets the grace period and no more: gRPC's Shutdown may
  // take longer than its deadline to wind down connections and threads.
  std::promise<void> rpcs_done;
  std::thread stop_jobs([&jobs, deadline, done = rpcs_done.get_future()] {
    done.wait_until(deadline);
    jobs.RequestStop();
  });
  server->Shutdown(deadline);
  rpcs_done.set_value();
  stop_jobs.join();
  if (http) http->Stop();
  jobs.Stop();
  server->Wait();
  model_watch.join();
  log.Info("shutdown.done", {});
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return Serve(argc, argv); }
