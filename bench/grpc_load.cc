// grpc_load: Recognize round trips against a running sightlined.
//
// Starts nothing: point it at a server (or replicas) that already holds
// models (see run_server_bench.sh, run_fleet_bench.sh). Each client thread sends the same story_1
// snapshot, categories empty (every stored model), one request at a time, and records each round
// trip; at the end it prints p50/p99 latency and requests/s.
// --floor sends one object of a type no model has instead: the same RPC
// path with next to no recognition work, so the difference to a normal run
// is what recognition costs inside the server. --queries sends the story_1
// queries the original was timed on (../shared/data/benchmarks/
// queries_story1.csv) in turn instead of one snapshot, and also prints the
// median over the queries of each query's median round trip, the figure
// bench/peer_comparison reports in process. --http sends the same request
// as JSON to the servers' HTTP/JSON port (POST /v1/RecognitionService/
// Recognize, HTTPS with --ca-file or --tls) and parses the JSON answer, as a
// web client would (with nlohmann, requests/json_reader.h). --objects N
// sends a crowd of N objects instead (bench/crowd_request.h): the gateway's
// cost on a large body.
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_data.h"
#include "bench/crowd_request.h"
#include "clients/channel_credentials.h"
#include "convert/proto_conversion.h"
#include "formats/demonstration_file.h"
#include "requests/json_reader.h"
#include "sightline/v1/recognition.grpc.pb.h"
#include "tests/support/benchmark_queries.h"

// Last: its <resolv.h> defines _res, which breaks Eigen's headers above.
#include <httplib.h>

namespace sightline::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct ThreadResult {
  std::vector<double> latencies_ms;
  std::vector<std::vector<double>> latencies_ms_per_query;  // --queries
  int errors = 0;
  std::string first_error;
};

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::nan("");
  const size_t rank =
      static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}

// The request every thread sends: the middle snapshot of `category` in
// `file`, as the robot would report it.
v1::RecognizeRequest MakeRequest(const std::filesystem::path& file, const std::string& category) {
  for (const auto& scene : formats::ParseDemonstrationJson(testing::ReadFile(file))) {
    if (scene.header.category() != category || scene.snapshots.empty()) continue;
    v1::RecognizeRequest request;
    *request.mutable_objects() = scene.snapshots[scene.snapshots.size() / 2].objects();
    return request;
  }
  throw std::runtime_error(file.string() + " has no snapshots of " + category);
}

int Run(int argc, char** argv) {
  CLI::App app{"grpc_load: Recognize latency and throughput against a running sightlined"};
  std::vector<std::string> servers;
  int threads = 2;
  double seconds = 0.0;
  long requests = 0;
  int warmup = 20;
  std::string category = "Gedeck_Ende";
  bool floor_only = false;
  int crowd = 0;
  bool queries_mode = false;
  bool http = false;
  app.add_option("--server", servers,
                 "HOST:PORT of a running sightlined; several (comma-separated: replicas) "
                 "take the client threads in turn")
      ->required()
      ->delimiter(',');
  app.add_option("--threads", threads, "client threads, one channel each")
      ->check(CLI::Range(1, 256));
  auto* by_time = app.add_option("--seconds", seconds, "run this long")->check(CLI::PositiveNumber);
  auto* by_count = app.add_option("--requests", requests, "send this many requests in all")
                       ->check(CLI::PositiveNumber);
  by_time->excludes(by_count);
  app.add_option("--warmup", warmup, "unmeasured requests per thread first")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--category", category, "story_1 category whose middle snapshot is sent");
  auto* floor_flag = app.add_flag("--floor", floor_only,
                                  "send one object of a type no model has (RPC overhead only)");
  auto* queries_flag = app.add_flag("--queries", queries_mode,
                                    "send the original's 285 story_1 benchmark queries in turn")
                           ->excludes(floor_flag);
  app.add_flag("--http", http,
               "--server names HTTP/JSON ports (sightlined --http-listen): POST JSON instead of "
               "gRPC (not with --queries)")
      ->excludes(queries_flag);
  app.add_option("--objects", crowd,
                 "send a crowd of this many objects copied from story_1's snapshots, with "
                 "noise, half without ids")
      ->check(CLI::PositiveNumber)
      ->excludes(floor_flag)
      ->excludes(queries_flag);
  clients::ChannelSecurity security;
  clients::AddChannelSecurityOptions(app, security);
  CLI11_PARSE(app, argc, argv);
  // A channel per thread, with its own connection (local subchannel pool):
  // two robots, not two callers multiplexed on one connection.
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  try {
    grpc::ChannelArguments arguments;
    arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    for (int index = 0; index < threads; ++index) {
      channels.push_back(
          clients::OpenChannel(servers[index % servers.size()], security, arguments));
    }
  } catch (const clients::ChannelSecurityError& e) {
    std::fprintf(stderr, "grpc_load: %s\n", e.what());
    return 2;
  }
  if (seconds == 0.0 && requests == 0) seconds = 10.0;

  const auto data_dir = FindDataOrExplain("grpc_load");
  if (!data_dir) return 0;
  v1::RecognizeRequest request =
      MakeRequest(*data_dir / "demonstrations" / "story_1.json", category);
  if (crowd > 0) request = MakeCrowdRequest(*data_dir / "demonstrations" / "story_1.json", crowd);
  if (floor_only) {
    request.mutable_objects()->DeleteSubrange(1, request.objects_size() - 1);
    request.mutable_objects(0)->set_type("grpc_load_floor");
  }
  std::vector<v1::RecognizeRequest> query_requests;
  if (queries_mode) {
    for (const auto& query :
         testing::ReadQueries(*data_dir / "benchmarks" / "queries_story1.csv")) {
      v1::RecognizeRequest& query_request = query_requests.emplace_back();
      for (const auto& object : query.objects)
        *query_request.add_objects() = convert::ToProto(object);
    }
  }
  std::atomic<size_t> next_query{0};

  std::vector<ThreadResult> results(threads);
  std::atomic<long> remaining{requests};
  std::atomic<bool> ready_to_measure{false};
  std::atomic<int> warmed_up{0};
  Clock::time_point measure_start;
  Clock::time_point deadline;

  auto client = [&](int index) {
    const std::string& server = servers[index % servers.size()];
    auto stub = v1::RecognitionService::NewStub(channels[index]);
    std::unique_ptr<httplib::Client> web;
    std::string body;
    if (http) {
      const std::string url = (security.uses_tls() ? "https://" : "http://") + server;
      web = security.cert_file.empty()
                ? std::make_unique<httplib::Client>(url)
                : std::make_unique<httplib::Client>(url, security.cert_file, security.key_file);
      web->set_read_timeout(std::chrono::seconds(10));
      web->set_keep_alive(true);
      web->set_tcp_nodelay(true);
      if (!security.ca_file.empty()) web->set_ca_cert_path(security.ca_file.c_str());
      if (!security.token.empty()) web->set_bearer_token_auth(security.token);
      google::protobuf::util::MessageToJsonString(request, &body);
    }
    ThreadResult& result = results[index];
    result.latencies_ms_per_query.resize(query_requests.size());
    // One Recognize over HTTP/JSON: the same answer, parsed from JSON.
    auto post = [&](v1::RecognizeResponse& response) -> grpc::Status {
      auto answer = web->Post("/v1/RecognitionService/Recognize", body, "application/json");
      if (!answer) return {grpc::StatusCode::UNAVAILABLE, httplib::to_string(answer.error())};
      if (answer->status != 200) {
        return {grpc::StatusCode::UNKNOWN,
                "HTTP " + std::to_string(answer->status) + ": " + answer->body};
      }
      // Read as the gateway reads bodies (nlohmann, about 100 MB/s, as fast
      // as a web client's JSON parser), not with protobuf's own parser, which
      // would put a slower client's cost into the gateway's figures.
      const google::protobuf::FieldDescriptor* over = nullptr;
      if (requests::ReadJson(answer->body, {}, response, over) != requests::JsonRead::kRead) {
        response.Clear();
        if (!google::protobuf::util::JsonStringToMessage(answer->body, &response).ok())
          return {grpc::StatusCode::INTERNAL, "the answer is not a RecognizeResponse"};
      }
      return grpc::Status::OK;
    };
    auto call = [&](const v1::RecognizeRequest& sent) -> bool {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      v1::RecognizeResponse response;
      const grpc::Status status =
          http ? post(response) : stub->Recognize(&context, sent, &response);
      // A scene snapshot must be recognized; the floor object cannot be, and
      // a benchmark query need not be.
      if (status.ok() && (floor_only || queries_mode || response.instances_size() > 0)) return true;
      ++result.errors;
      if (result.first_error.empty()) {
        result.first_error = status.ok() ? "no instances in the response"
                                         : "gRPC status " + std::to_string(status.error_code()) +
                                               ": " + status.error_message();
      }
      return false;
    };
    // With --queries the threads take the queries in turn from one counter.
    auto next = [&]() -> size_t {
      return query_requests.empty() ? 0 : next_query.fetch_add(1) % query_requests.size();
    };
    auto sent = [&](size_t q) -> const v1::RecognizeRequest& {
      return query_requests.empty() ? request : query_requests[q];
    };
    for (int i = 0; i < warmup; ++i) call(sent(next()));
    // Measurement starts when every thread has its connection warm.
    warmed_up.fetch_add(1);
    // Sleeping, not spinning: a spinning client would take a core from the server.
    while (!ready_to_measure.load()) std::this_thread::sleep_for(std::chrono::microseconds(100));
    while (true) {
      if (requests > 0 ? remaining.fetch_sub(1) <= 0 : Clock::now() >= deadline) break;
      const size_t q = next();
      const auto start = Clock::now();
      if (call(sent(q))) {
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
        result.latencies_ms.push_back(ms);
        if (!query_requests.empty()) result.latencies_ms_per_query[q].push_back(ms);
      }
    }
  };

  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(client, i);
  while (warmed_up.load() < threads) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  measure_start = Clock::now();
  deadline = measure_start +
             std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  ready_to_measure.store(true);
  for (auto& thread : pool) thread.join();
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - measure_start).count();

  std::vector<double> all;
  int errors = 0;
  for (const ThreadResult& result : results) {
    all.insert(all.end(), result.latencies_ms.begin(), result.latencies_ms.end());
    errors += result.errors;
    if (!result.first_error.empty()) {
      std::fprintf(stderr, "grpc_load: %d errors in a thread, the first: %s\n", result.errors,
                   result.first_error.c_str());
    }
  }
  std::sort(all.begin(), all.end());
  // Per query, the median of its round trips; then the median of those.
  std::vector<double> query_medians;
  for (size_t q = 0; q < query_requests.size(); ++q) {
    std::vector<double> times;
    for (const ThreadResult& result : results) {
      times.insert(times.end(), result.latencies_ms_per_query[q].begin(),
                   result.latencies_ms_per_query[q].end());
    }
    if (times.empty()) continue;
    std::sort(times.begin(), times.end());
    query_medians.push_back(Percentile(times, 50));
  }
  std::sort(query_medians.begin(), query_medians.end());
  std::string server;
  for (const std::string& address : servers) server += (server.empty() ? "" : ",") + address;
  std::printf(
      "grpc_load: server %s transport %s mode %s threads %d objects %s requests %zu errors %d "
      "seconds %.2f rps %.1f p50_ms %.3f p99_ms %.3f max_ms %.3f",
      server.c_str(),
      http ? (security.uses_tls() ? "https" : "http") : (security.uses_tls() ? "grpcs" : "grpc"),
      floor_only ? "floor" : (queries_mode ? "queries" : (crowd > 0 ? "crowd" : "snapshot")),
      threads, queries_mode ? "per-query" : std::to_string(request.objects_size()).c_str(),
      all.size(), errors, elapsed_s, static_cast<double>(all.size()) / elapsed_s,
      Percentile(all, 50), Percentile(all, 99), all.empty() ? std::nan("") : all.back());
  if (queries_mode) {
    std::printf(" queries %zu queries_measured %zu query_median_ms %.3f", query_requests.size(),
                query_medians.size(), Percentile(query_medians, 50));
  }
  std::printf("\n");
  return errors == 0 && !all.empty() ? 0 : 1;
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  // HTTPS writes go through OpenSSL; a closed connection must fail the call,
  // not raise SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return sightline::bench::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grpc_load: %s\n", e.what());
    return 1;
  }
}
