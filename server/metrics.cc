#include "server/metrics.h"

#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace sightline::server {

namespace {

// The shortest text that reads back as `value` (0.0005, not 0.00050000000000000001).
std::string Number(double value) {
  char text[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(text, sizeof text, "%.*g", precision, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  return text;
}

void Header(std::ostringstream& out, std::string_view name, std::string_view help,
            std::string_view type) {
  out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n';
}

}  // namespace

std::string LabelValue(std::string_view value) {
  std::string escaped;
  escaped.reserve(value.size());
  for (char c : value) {
    if (c == '\\' || c == '"') escaped += '\\';
    if (c == '\n') {
      escaped += "\\n";
      continue;
    }
    escaped += c;
  }
  return escaped;
}

void Metrics::Histogram::Observe(double seconds) {
  size_t bucket = 0;
  while (bucket < kLatencyBuckets.size() && seconds > kLatencyBuckets[bucket]) ++bucket;
  if (bucket < kLatencyBuckets.size()) ++buckets[bucket];
  ++count;
  sum += seconds;
}

void Metrics::ObserveRpc(std::string_view method, std::string_view code, std::string_view transport,
                         double seconds) {
  std::string labels = "method=\"" + LabelValue(method) + "\",code=\"" + LabelValue(code) +
                       "\",transport=\"" + LabelValue(transport) + '"';
  std::lock_guard lock(mutex_);
  rpc_latency_[std::move(labels)].Observe(seconds);
}

void Metrics::ObserveStore(std::string_view operation, std::string_view result, double seconds) {
  std::string labels =
      "operation=\"" + LabelValue(operation) + "\",result=\"" + LabelValue(result) + '"';
  std::lock_guard lock(mutex_);
  store_latency_[std::move(labels)].Observe(seconds);
}

void Metrics::CountHttp(std::string_view route, int status) {
  std::string labels =
      "route=\"" + LabelValue(route) + "\",status=\"" + std::to_string(status) + '"';
  std::lock_guard lock(mutex_);
  ++http_count_[std::move(labels)];
}

void Metrics::AddCallback(std::string name, std::string help, std::string type,
                          std::function<Samples()> read) {
  std::lock_guard lock(mutex_);
  callbacks_.push_back({std::move(name), std::move(help), std::move(type), std::move(read)});
}

std::string Metrics::Render() const {
  std::ostringstream out;
  auto histograms = [&](std::string_view name, std::string_view help,
                        const std::map<std::string, Histogram>& series) {
    Header(out, name, help, "histogram");
    for (const auto& [labels, h] : series) {
      uint64_t cumulative = 0;
      for (size_t i = 0; i < kLatencyBuckets.size(); ++i) {
        cumulative += h.buckets[i];
        out << name << "_bucket{" << labels << ",le=\"" << Number(kLatencyBuckets[i]) << "\"} "
            << cumulative << '\n';
      }
      out << name << "_bucket{" << labels << ",le=\"+Inf\"} " << h.count << '\n';
      out << name << "_sum{" << labels << "} " << Number(h.sum) << '\n';
      out << name << "_count{" << labels << "} " << h.count << '\n';
    }
  };
  std::vector<Callback> callbacks;
  {
    std::lock_guard lock(mutex_);
    Header(out, "sightline_rpc_requests_total", "RPCs finished, by method, code and transport.",
           "counter");
    for (const auto& [labels, h] : rpc_latency_)
      out << "sightline_rpc_requests_total{" << labels << "} " << h.count << '\n';
    histograms("sightline_rpc_duration_seconds",
               "Time from the arrival of an RPC to its status, by method, code and transport.",
               rpc_latency_);
    histograms("sightline_store_duration_seconds",
               "Time of one model store call, by operation and result.", store_latency_);
    Header(out, "sightline_http_requests_total",
           "HTTP requests answered by the gateway, by route and HTTP status.", "counter");
    for (const auto& [labels, count] : http_count_)
      out << "sightline_http_requests_total{" << labels << "} " << count << '\n';
    callbacks = callbacks_;
  }
  // Read outside the lock: a callback may take other locks (the model cache's).
  for (const Callback& c : callbacks) {
    Header(out, c.name, c.help, c.type);
    for (const auto& [labels, value] : c.read()) {
      out << c.name;
      if (!labels.empty()) out << '{' << labels << '}';
      out << ' ' << Number(value) << '\n';
    }
  }
  return out.str();
}

}  // namespace sightline::server
