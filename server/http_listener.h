#pragma once
// The HTTP port's sockets: binds host:port, accepts, finishes the TLS
// handshake (when configured) within a deadline, and serves each accepted
// connection on a thread of its own until the connection ends. A slow
// client therefore holds only its own connection, never the others'.
// Connections are capped in all and per client address; one over a cap is
// answered 503 at once and closed.

#include <openssl/ssl.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "server/http_stream.h"

namespace sightline::server {

class HttpListener {
 public:
  struct Options {
    std::string listen;  // host:port; port 0 picks a free one
    int max_connections = 256;
    int max_connections_per_client = 32;  // per client IP address
    std::chrono::milliseconds handshake_timeout{10'000};
    HttpStream::Limits stream;
    // Set: TLS, and called once for the listener's SSL context.
    std::function<bool(SSL_CTX&)> configure_tls;
  };
  // Serves one connection until it should close; runs on the connection's
  // own thread.
  using Serve = std::function<void(HttpStream&)>;
  // Told of each connection refused over a cap (for metrics).
  using Refused = std::function<void()>;

  HttpListener(Options options, Serve serve, Refused refused);
  ~HttpListener();
  HttpListener(const HttpListener&) = delete;
  HttpListener& operator=(const HttpListener&) = delete;

  // Binds and starts accepting; the bound port, or 0 with `error` set.
  int Start(std::string& error);
  // Stops accepting, ends every open connection and waits for their threads.
  void Stop();

 private:
  void Accept();
  void Run(int fd, const std::string& client);

  Options options_;
  Serve serve_;
  Refused refused_;
  SSL_CTX* tls_ = nullptr;
  int listen_fd_ = -1;
  int wake_fd_ = -1;  // an eventfd that ends the accept loop
  std::thread accepting_;

  std::mutex mutex_;
  std::condition_variable all_closed_;
  std::set<int> open_;                     // sockets of open connections
  std::map<std::string, int> per_client_;  // open connections per client address
  bool stopping_ = false;
};

}  // namespace sightline::server
