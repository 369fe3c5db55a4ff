#pragma once
// sightlined's HTTP/JSON port. Every `POST /v1/<Service>/<Method>` is
// forwarded to the process's own gRPC server over an in-process channel, so
// it meets the same validation, limits and error model as a gRPC call and
// is counted in the same metrics. Also serves /healthz, /readyz and
// /metrics.
//
// What a browser page or a hostile client could do to it is refused before
// a handler runs (docs/security.md): POST bodies must be application/json
// and no larger than the limit once decoded; a foreign Origin is refused,
// and with `check_host` so is a Host that is neither an IP address,
// localhost nor listed (DNS rebinding). Connections and their time limits
// are HttpListener's.

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "requests/validation.h"
#include "server/http_listener.h"
#include "server/metrics.h"

namespace grpc {
class Channel;
}

namespace sightline::server {

class HttpGateway {
 public:
  // What /readyz answers: 200 when ready, 503 when not, and the problems
  // that do not stop the server from serving (damaged models).
  struct Readiness {
    bool ready = false;
    std::vector<std::string> problems;
  };

  struct Options {
    // Address, connection caps and time limits, TLS. `configure_tls` is
    // kept for the gateway's lifetime (it may own what the context points to).
    HttpListener::Options listener;
    // Larger bodies, as sent or once decoded (Content-Encoding), get
    // 413 / RESOURCE_EXHAUSTED.
    size_t max_body_bytes{};
    // The server's element limits (requests::CountedFields): a body over one
    // is refused as soon as the element too many is read, before the rest is
    // decoded, with the refusal the server's validation would give.
    std::vector<requests::CountedField> counted_fields;
    // The deadline of every forwarded call: HTTP clients cannot send one.
    std::chrono::seconds max_call{300};
    // Refuse a Host header that is not an IP address, localhost or one of
    // `allowed_hosts` ("*" allows any).
    bool check_host = false;
    std::vector<std::string> allowed_hosts;
  };

  // `ready` answers /readyz; `channel` reaches this process's gRPC server.
  HttpGateway(std::shared_ptr<grpc::Channel> channel, Metrics& metrics,
              std::function<Readiness()> ready, Options options);
  ~HttpGateway();
  HttpGateway(const HttpGateway&) = delete;
  HttpGateway& operator=(const HttpGateway&) = delete;

  // Binds and starts serving; the bound port, or 0 (with `error` set).
  int Start(std::string& error);
  // Stops accepting and ends every connection.
  void Stop();

  // Answers the requests of one connection in turn until it should close.
  // The listener calls it for each connection; the fuzzer with its own.
  void ServeConnection(HttpStream& stream);

 private:
  class Router;

  std::shared_ptr<grpc::Channel> channel_;
  Metrics& metrics_;
  std::function<Readiness()> ready_;
  Options options_;
  std::unique_ptr<Router> router_;
  HttpListener listener_;
};

}  // namespace sightline::server
