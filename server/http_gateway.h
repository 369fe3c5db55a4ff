#pragma once
// sightlined's HTTP/JSON port. Every `POST /v1/<Service>/<Method>` is
// forwarded to the process's own gRPC server over an in-process channel, so
// it meets the same validation, limits and error model as a gRPC call and
// is counted in the same metrics. Also serves /healthz, /readyz and
// /metrics.

#include <openssl/ssl.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "server/metrics.h"

namespace grpc {
class Channel;
}
namespace httplib {
class Server;
}

namespace sightline::server {

class HttpGateway {
 public:
  struct Options {
    std::string listen;       // host:port; port 0 picks a free one
    int threads = 4;          // requests served at once
    size_t max_body_bytes{};  // larger bodies get 413 / RESOURCE_EXHAUSTED
    // The deadline of every forwarded call: HTTP clients cannot send one.
    std::chrono::seconds max_call{300};
    // Set: HTTPS, and called once for the server's SSL context; kept for
    // the gateway's lifetime (it may own what the context points to).
    std::function<bool(SSL_CTX&)> configure_tls;
  };

  // `ready` answers /readyz; `channel` reaches this process's gRPC server.
  HttpGateway(std::shared_ptr<grpc::Channel> channel, Metrics& metrics, std::function<bool()> ready,
              Options options);
  ~HttpGateway();
  HttpGateway(const HttpGateway&) = delete;
  HttpGateway& operator=(const HttpGateway&) = delete;

  // Binds and starts serving; the bound port, or 0 (with `error` set).
  int Start(std::string& error);
  // Stops accepting and waits for the serving thread.
  void Stop();

 private:
  void Route();

  std::shared_ptr<grpc::Channel> channel_;
  Metrics& metrics_;
  std::function<bool()> ready_;
  Options options_;
  std::unique_ptr<httplib::Server> http_;
  std::thread serving_;
};

}  // namespace sightline::server
