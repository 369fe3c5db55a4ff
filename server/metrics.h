#pragma once
// The server's metrics, rendered in Prometheus' text exposition format for
// /metrics. Counters and histograms are recorded where things happen; gauges
// and counters kept by other parts (cache sizes, job outcomes) are read at
// scrape time through callbacks, so those parts need not know about metrics.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::server {

class Metrics {
 public:
  // Upper bounds of the latency buckets, seconds: 0.5 ms to 30 s.
  static constexpr std::array<double, 14> kLatencyBuckets = {
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 10, 30};

  // One finished RPC. `transport` is "grpc" or "http" (calls through the
  // HTTP/JSON gateway).
  void ObserveRpc(std::string_view method, std::string_view code, std::string_view transport,
                  double seconds);
  // One call into the model store; `result` names its status code ("ok", "not_found", ...).
  void ObserveStore(std::string_view operation, std::string_view result, double seconds);
  // One HTTP request answered by the gateway itself, whatever the path.
  void CountHttp(std::string_view route, int status);

  // A value read when /metrics is scraped. `type` is "gauge" or "counter";
  // `read` returns one sample per label set, e.g. {{"state=\"FAILED\"", 3}}.
  using Samples = std::vector<std::pair<std::string, double>>;
  void AddCallback(std::string name, std::string help, std::string type,
                   std::function<Samples()> read);

  std::string Render() const;

 private:
  struct Histogram {
    std::array<uint64_t, kLatencyBuckets.size()> buckets{};  // not cumulative
    uint64_t count = 0;
    double sum = 0;
    void Observe(double seconds);
  };
  struct Callback {
    std::string name, help, type;
    std::function<Samples()> read;
  };

  mutable std::mutex mutex_;
  // Keyed by the rendered label set, e.g. method="Recognize",code="OK".
  std::map<std::string, Histogram> rpc_latency_;
  std::map<std::string, Histogram> store_latency_;
  std::map<std::string, uint64_t> http_count_;
  std::vector<Callback> callbacks_;
};

// A Prometheus label value with \, " and newlines escaped.
std::string LabelValue(std::string_view value);

}  // namespace sightline::server
