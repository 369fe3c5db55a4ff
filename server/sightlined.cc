#include "server/sightlined.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>

#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "formats/demonstration_file.h"
#include "server/environment_cache.h"
#include "server/http_gateway.h"
#include "server/http_listener.h"
#include "server/https_identity.h"
#include "server/job_runner.h"
#include "server/metered_model_store.h"
#include "server/metrics.h"
#include "server/model_cache.h"
#include "server/process_memory.h"
#include "server/rpc_interceptor.h"
#include "server/services.h"

namespace sightline::server {
namespace {

// Prepared occupancy maps kept in memory (a 25M-cell map takes ~125 MB).
constexpr size_t kCachedEnvironments = 8;

// How long the model watch waits for the store at a time: also how long a
// shutdown waits for the watch to end.
constexpr std::chrono::milliseconds kModelWatchWait{100};

// At shutdown, once no handler runs: how long gRPC has for the calls it has
// received but not yet handed to one.
constexpr std::chrono::milliseconds kCallsInQueue{200};

// How often the model watch asks whether the store answers (/readyz), and
// how long a probe may take before the store counts as not answering.
constexpr std::chrono::milliseconds kStoreProbeInterval{1000};
constexpr std::chrono::milliseconds kStorePatience{2000};

// The directory of a sqlite:// store's file; empty for other stores.
std::filesystem::path SqliteDirectory(const std::string& store_url) {
  const std::filesystem::path file = storage::SqliteFile(store_url);
  if (file.empty()) return {};
  return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}

std::string DefaultWorkerId() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + "-" + std::to_string(getpid());
}

}  // namespace

// What the services share and the services themselves, built once the
// store is open; members in dependency order, so they are destroyed in
// reverse.
class ServiceSet {
 public:
  ServiceSet(std::unique_ptr<storage::ModelStore> opened, const ServerOptions& o, bool auth,
             const core::SymmetryTable& symmetries, const core::NormalTable& normals, Logger& log,
             std::atomic<bool>& shutting_down)
      : store(std::move(opened)),
        metered_store(*store, metrics),
        cache(metered_store, o.model_refresh, log),
        jobs(metered_store, cache, log,
             {o.worker_id, o.learn_workers, o.selection_threads, o.job_lease,
              std::chrono::milliseconds(500), symmetries, o.learn_memory_mb * 1e6,
              "--learn-memory-mb"}),
        environment_cache(metered_store, kCachedEnvironments),
        streams({o.max_streams, o.stream_idle, o.max_call}),
        watches(
            {.max_streams = o.max_watches, .what = "WatchJob streams", .flag = "--max-watches"}),
        access(metered_store, {auth, o.token_cache, o.rate, o.auth_failures}),
        planning({o.plan_threads, o.plan_queue, o.nbv_threads}),
        context{metered_store,
                access,
                cache,
                jobs,
                log,
                o.limits,
                shutting_down,
                calls,
                environment_cache,
                streams,
                watches,
                symmetries,
                normals,
                planning,
                o.session_timeout,
                o.session_retention,
                o.max_call,
                o.watch_idle},
        demonstrations(context),
        models(context),
        recognition(context),
        environments(context),
        search(context),
        admin(context) {
    AddMetricCallbacks(o);
  }

  std::array<grpc::Service*, 6> Services() {
    return {&demonstrations, &models, &recognition, &environments, &search, &admin};
  }

  std::unique_ptr<storage::ModelStore> store;
  Metrics metrics;
  MeteredModelStore metered_store;
  ModelCache cache;
  JobRunner jobs;
  EnvironmentCache environment_cache;
  StreamGuard streams;
  StreamGuard watches;
  CallsUnderWay calls;
  AccessControl access;
  PlanningPool planning;
  ServiceContext context;
  DemonstrationService demonstrations;
  ModelService models;
  RecognitionService recognition;
  EnvironmentService environments;
  SearchService search;
  AdminService admin;

 private:
  // What /metrics reads from other parts when it is scraped.
  void AddMetricCallbacks(const ServerOptions& o) {
    using Samples = Metrics::Samples;
    Samples limits = {{"flag=\"--max-streams\"", double(o.max_streams)},
                      {"flag=\"--max-watches\"", double(o.max_watches)}};
    requests::Limits settable = o.limits;  // Settable() hands out pointers to set
    for (const requests::Limit* limit : settable.Settable())
      limits.push_back({"flag=\"" + std::string(limit->flag) + "\"", double(limit->value)});
    metrics.AddCallback("sightline_limit",
                        "The limits set by flags, each named by its flag; what they cap is "
                        "shown beside (sightline_streams_open, sightline_jobs_unfinished, ...).",
                        "gauge", [limits] { return limits; });
    metrics.AddCallback("sightline_model_cache_models", "Model versions loaded for recognition.",
                        "gauge", [this] {
                          return Samples{{"", double(cache.size())}};
                        });
    metrics.AddCallback("sightline_models_damaged",
                        "Model versions whose stored record is damaged; recognition skips them.",
                        "gauge", [this] {
                          return Samples{{"", double(cache.Damaged().size())}};
                        });
    metrics.AddCallback("sightline_streams_open", "Upload streams open now, of --max-streams.",
                        "gauge", [this] {
                          return Samples{{"", double(streams.open())}};
                        });
    metrics.AddCallback("sightline_watches_open", "WatchJob streams open now, of --max-watches.",
                        "gauge", [this] {
                          return Samples{{"", double(watches.open())}};
                        });
    metrics.AddCallback("sightline_planning_calls",
                        "Next-best-view calls planning now (running, of --plan-threads) and "
                        "waiting for a planning thread (queued, of --plan-queue).",
                        "gauge", [this] {
                          return Samples{{"state=\"running\"", double(planning.running())},
                                         {"state=\"queued\"", double(planning.queued())}};
                        });
    metrics.AddCallback("sightline_planning_refused_total",
                        "Next-best-view calls refused because --plan-queue calls waited.",
                        "counter", [this] {
                          return Samples{{"", double(planning.refused())}};
                        });
    metrics.AddCallback("sightline_search_sessions_active",
                        "Search sessions active in the store, of every namespace (the same "
                        "figure on every replica of a fleet).",
                        "gauge", [this] {
                          auto active = metered_store.CountActiveSearches("");
                          return active.ok() ? Samples{{"", double(*active)}} : Samples{};
                        });
    metrics.AddCallback("sightline_jobs_unfinished",
                        "Learning jobs queued or running in the store, of every namespace (the "
                        "same figure on every replica of a fleet).",
                        "gauge", [this] {
                          auto unfinished = metered_store.CountUnfinishedJobs("");
                          return unfinished.ok() ? Samples{{"", double(*unfinished)}} : Samples{};
                        });
    metrics.AddCallback("sightline_jobs_running", "Learning jobs this process runs now.", "gauge",
                        [this] {
                          return Samples{{"", double(jobs.counts().running)}};
                        });
    metrics.AddCallback("sightline_jobs_finished_total",
                        "Learning jobs this process finished, by outcome.", "counter", [this] {
                          const auto counts = jobs.counts();
                          return Samples{{"outcome=\"succeeded\"", double(counts.succeeded)},
                                         {"outcome=\"failed\"", double(counts.failed)}};
                        });
    metrics.AddCallback("process_resident_memory_bytes", "Resident memory of this process.",
                        "gauge", [] {
                          return Samples{{"", ResidentBytes()}};
                        });
    metrics.AddCallback(
        "sightline_heap_bytes",
        "Heap memory handed out and not freed (in_use), and what the heap holds "
        "from the system for it (reserved).",
        "gauge", [] {
          const HeapBytes heap = ReadHeapBytes();
          return Samples{{"state=\"in_use\"", heap.in_use}, {"state=\"reserved\"", heap.reserved}};
        });
  }
};

Sightlined::Sightlined(ServerOptions options, Logger& log)
    : options_(std::move(options)), log_(log), store_health_(kStorePatience) {}

Sightlined::~Sightlined() { Shutdown(std::chrono::system_clock::now()); }

Sightlined::StartError Sightlined::CheckTls() {
  const TlsFiles& files = options_.tls;
  std::string invalid;
  if (files.cert.empty() != files.key.empty())
    invalid = files.cert.empty() ? "--tls-key needs --tls-cert" : "--tls-cert needs --tls-key";
  else if (!files.client_ca.empty() && files.cert.empty())
    invalid = "--tls-client-ca needs --tls-cert and --tls-key";
  else if (options_.plaintext && !files.cert.empty())
    invalid = "--plaintext contradicts --tls-cert";
  if (invalid.empty() && !files.cert.empty()) {
    try {
      tls_ = std::make_unique<ServerTls>(files);
    } catch (const TlsFileError& e) {
      invalid = e.what();
    }
  }
  if (!invalid.empty()) {
    log_.Error("startup.tls_invalid", {{"error", invalid}});
    return StartError::kInvalidConfig;
  }
  if (!tls_ && !options_.plaintext && !loopback_) {
    log_.Error("startup.plaintext_refused",
               {{"listen", options_.listen},
                {"http_listen", options_.http_listen},
                {"error",
                 "refusing to serve without TLS on a non-loopback address: pass --tls-cert and "
                 "--tls-key, or --plaintext"}});
    return StartError::kInvalidConfig;
  }
  return StartError::kNone;
}

Sightlined::StartError Sightlined::LoadObjectDatabase() {
  if (options_.object_db.empty()) return StartError::kNone;
  std::ifstream in(options_.object_db);
  std::stringstream text;
  text << in.rdbuf();
  try {
    google::protobuf::RepeatedPtrField<v1::ObjectType> types;
    for (auto& type : formats::ParseObjectDatabaseJson(text.str())) *types.Add() = type;
    convert::MergeSymmetries(types, symmetries_);
    convert::MergeNormals(types, normals_);
  } catch (const formats::FormatError& e) {
    log_.Error("startup.object_db_invalid", {{"file", options_.object_db}, {"error", e.what()}});
    return StartError::kInvalidConfig;
  }
  return StartError::kNone;
}

Sightlined::StartError Sightlined::Start() {
  if (options_.worker_id.empty()) options_.worker_id = DefaultWorkerId();
  const ServerOptions& o = options_;
  loopback_ = IsLoopbackListenAddress(o.listen) &&
              (o.http_listen.empty() || IsLoopbackListenAddress(o.http_listen));
  auth_ =
      o.auth == ServerOptions::Auth::kOn || (o.auth == ServerOptions::Auth::kAuto && !loopback_);
  // TLS is checked before anything else starts, so a bad file ends the
  // process with a message naming it instead of a gRPC abort later.
  if (StartError e = CheckTls(); e != StartError::kNone) return e;
  if (StartError e = LoadObjectDatabase(); e != StartError::kNone) return e;

  const std::string shown_store = storage::RedactedStoreUrl(o.store_url);
  auto opened = storage::OpenModelStore(o.store_url, o.store);
  if (!opened.ok()) {
    log_.Error("startup.store_unavailable",
               {{"store", shown_store}, {"error", opened.status().message()}});
    return StartError::kStoreUnavailable;
  }
  services_ = std::make_unique<ServiceSet>(std::move(*opened), o, auth_, symmetries_, normals_,
                                           log_, shutting_down_);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(
      o.listen, tls_ ? tls_->GrpcCredentials() : grpc::InsecureServerCredentials(), &port_);
  // gRPC binds with SO_REUSEPORT by default: a second server on a taken port
  // would start and silently share its traffic instead of failing.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // A connection that has not finished its TLS handshake and sent its
  // HTTP/2 preface and SETTINGS by then is closed, as on the HTTPS port.
  builder.AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
                             static_cast<int>(HttpListener::Options{}.handshake_timeout.count()));
  builder.SetMaxReceiveMessageSize(o.max_message_mb * 1024 * 1024);
  // gRPC checks that limit before it inflates a compressed message, not
  // while: a 1 MB gzip body became 1 GB. Compressed requests are refused
  // (UNIMPLEMENTED, before inflating); gRPC's clients do not compress
  // unless told to.
  builder.SetCompressionAlgorithmSupportStatus(GRPC_COMPRESS_DEFLATE, false);
  builder.SetCompressionAlgorithmSupportStatus(GRPC_COMPRESS_GZIP, false);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, o.threads);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<RpcInterceptorFactory>(services_->metrics, log_));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  // No thread quota: the sync server refuses any call that finds the quota
  // used up (RESOURCE_EXHAUSTED "Server Threadpool Exhausted"), and every open
  // WatchJob stream holds a thread for the whole job, so a cap of threads + 2
  // let a few `sightline learn` watchers lock robots out of Recognize.
  for (grpc::Service* service : services_->Services()) builder.RegisterService(service);
  grpc_ = builder.BuildAndStart();
  if (!grpc_ || port_ == 0) {
    log_.Error("startup.listen_failed", {{"listen", o.listen}});
    return StartError::kListenFailed;
  }

  if (!o.http_listen.empty()) {
    grpc::ChannelArguments arguments;
    arguments.SetMaxReceiveMessageSize(-1);
    arguments.SetMaxSendMessageSize(-1);
    // Ready: the newest models are loaded, not shutting down and the store
    // answers. Damaged models are named but do not make it unready: every
    // other model still answers.
    auto ready = [this] {
      const std::optional<std::string> store_problem = store_health_.Problem();
      HttpGateway::Readiness readiness{models_loaded_ && !shutting_down_ && !store_problem,
                                       services_->cache.Damaged()};
      if (!models_loaded_) readiness.problems.push_back("loading the newest models");
      if (store_problem) readiness.problems.push_back(*store_problem);
      return readiness;
    };
    HttpGateway::Options gateway;
    gateway.listener.listen = o.http_listen;
    gateway.listener.max_connections = o.http_max_connections;
    gateway.listener.max_connections_per_client = o.http_max_connections_per_client;
    if (tls_) gateway.listener.configure_tls = HttpsContextSetup(*tls_);
    gateway.max_body_bytes = static_cast<size_t>(o.max_message_mb) << 20;
    gateway.counted_fields = requests::CountedFields(o.limits);
    gateway.max_call = o.max_call;
    // With auth on, a page that reaches the port by DNS rebinding has no
    // token to send; with it off, the Host header is what tells.
    gateway.check_host = !auth_;
    gateway.allowed_hosts = o.http_allowed_hosts;
    http_ = std::make_unique<HttpGateway>(grpc_->InProcessChannel(arguments), services_->metrics,
                                          ready, std::move(gateway));
    std::string error;
    http_port_ = http_->Start(error);
    if (http_port_ == 0) {
      log_.Error("startup.http_listen_failed", {{"http_listen", o.http_listen}, {"error", error}});
      return StartError::kListenFailed;
    }
  }
  // Listening already (/healthz answers, /readyz says not ready), so a
  // slow load is seen as such rather than as a dead process.
  const auto loading = std::chrono::steady_clock::now();
  auto loaded = services_->cache.Preload(std::string(storage::kDefaultNamespace));
  if (loaded.ok()) {
    log_.Info("startup.models_loaded",
              {{"namespace", storage::kDefaultNamespace},
               {"models", static_cast<int64_t>(*loaded)},
               {"ms", std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::steady_clock::now() - loading)
                          .count()}});
  } else {
    log_.Warn("startup.models_not_loaded", {{"error", loaded.status().message()}});
  }
  models_loaded_ = true;
  serving_ = true;
  services_->jobs.Start();
  grpc_->GetHealthCheckService()->SetServingStatus(true);
  ProbeStore();  // so /readyz knows from the start
  model_watch_ = std::thread([this] { WatchModels(); });
  const std::string host = o.listen.substr(0, o.listen.rfind(':'));
  const char* tls_mode = !tls_ ? "off" : tls_->requires_client_cert() ? "mtls" : "tls";
  log_.Info("startup.serving", {{"listen", host + ":" + std::to_string(port_)},
                                {"port", port_},
                                {"store", shown_store},
                                {"worker", o.worker_id},
                                {"threads", o.threads},
                                {"tls", tls_mode},
                                {"auth", auth_ ? "on" : "off"},
                                {"http_port", http_port_}});
  if (!auth_ && !loopback_) {
    log_.Warn("startup.auth_off", {{"error",
                                    "--auth off on a non-loopback address: anyone who "
                                    "reaches the port may read and change every model"}});
  }
  return StartError::kNone;
}

// Model versions written by other replicas reach this one's cache as soon
// as the store tells (PostgreSQL NOTIFY); --model-refresh polls besides.
void Sightlined::WatchModels() {
  bool watching = true;
  auto next_probe = std::chrono::steady_clock::now() + kStoreProbeInterval;
  while (!shutting_down_) {
    if (std::chrono::steady_clock::now() >= next_probe) {
      ProbeStore();
      next_probe = std::chrono::steady_clock::now() + kStoreProbeInterval;
    }
    auto changed = services_->store->WaitForModelChange(kModelWatchWait);
    if (!changed.ok()) {
      if (watching) log_.Warn("store.watch_failed", {{"error", changed.status().message()}});
      watching = false;
      std::this_thread::sleep_for(kModelWatchWait);
      continue;
    }
    watching = true;
    if (*changed) services_->cache.Changed();
  }
}

void Sightlined::ProbeStore() {
  store_health_.ProbeStarted();
  const auto answered = services_->store->LatestModelVersions(storage::kDefaultNamespace);
  std::optional<std::string> problem;
  if (!answered.ok()) {
    problem = "the store does not answer: " + answered.status().message();
  } else if (const auto dir = SqliteDirectory(options_.store_url);
             !dir.empty() && options_.min_free_disk_mb > 0) {
    std::error_code error;
    const auto space = std::filesystem::space(dir, error);
    const auto free_mb = static_cast<int64_t>(space.available / (1024 * 1024));
    if (!error && free_mb < options_.min_free_disk_mb) {
      problem = "the store's disk has " + std::to_string(free_mb) + " MiB free, less than " +
                std::to_string(options_.min_free_disk_mb) + " (--min-free-disk-mb)";
    }
  }
  store_health_.ProbeEnded(std::move(problem));
}

void Sightlined::ReloadTls() {
  if (!tls_) {
    log_.Info("tls.reload_skipped", {{"reason", "TLS is off"}});
    return;
  }
  try {
    tls_->Reload();
    log_.Info("tls.reloaded", {{"cert", options_.tls.cert},
                               {"key", options_.tls.key},
                               {"client_ca", options_.tls.client_ca}});
  } catch (const TlsFileError& e) {
    log_.Error("tls.reload_failed", {{"error", e.what()}});
  }
}

void Sightlined::Shutdown(std::chrono::system_clock::time_point deadline) {
  if (!serving_) return;
  serving_ = false;
  shutting_down_ = true;
  grpc_->GetHealthCheckService()->SetServingStatus(false);
  JobRunner& jobs = services_->jobs;
  jobs.Notify();
  // A running job gets the grace period and no more: gRPC's Shutdown may
  // take longer than its deadline to wind down connections and threads.
  std::promise<void> rpcs_done;
  std::thread stop_jobs([&jobs, deadline, done = rpcs_done.get_future()] {
    done.wait_until(deadline);
    jobs.RequestStop();
  });
  // Every call under way gets the grace period; gRPC then gets a moment for
  // the calls it has received but not yet handed to a handler (Serve refuses
  // them), and cuts the connections of clients that are not reading theirs.
  services_->calls.WaitIdle(deadline);
  grpc_->Shutdown(std::min(deadline, std::chrono::system_clock::now() + kCallsInQueue));
  rpcs_done.set_value();
  stop_jobs.join();
  if (http_) http_->Stop();
  jobs.Stop();
  grpc_->Wait();
  model_watch_.join();
  log_.Info("shutdown.done", {});
}

}  // namespace sightline::server
