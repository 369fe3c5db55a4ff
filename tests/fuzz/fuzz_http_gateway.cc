// libFuzzer target: the HTTP gateway's handling of what one client sends
// on one connection (server/http_gateway.h): request heads and their
// framing, admission (Host, Origin, Content-Type, Content-Length,
// Transfer-Encoding, Content-Encoding), chunked and compressed bodies
// against a 64 kB limit, keep-alive sequences of requests, and the
// forwarding to a gRPC server. The input is the client's bytes, sent over
// a socketpair and then closed; the gateway answers through an in-process
// gRPC server whose methods are all unimplemented, so every API call ends
// UNIMPLEMENTED after its body was read and transcoded. Every answer must be an HTTP response
// (or nothing); any crash, hang (libFuzzer's -timeout) or sanitizer report
// is a finding.

#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "server/http_gateway.h"
#include "server/http_stream.h"
#include "sightline/v1/recognition.grpc.pb.h"

namespace {

using sightline::server::HttpGateway;
using sightline::server::HttpStream;

struct Backend {
  Backend() {
    // The base class of a service answers every method UNIMPLEMENTED.
    grpc::ServerBuilder builder;
    builder.RegisterService(&unimplemented);
    server = builder.BuildAndStart();
    HttpGateway::Options options;
    options.listener.listen = "127.0.0.1:0";  // never started: the fuzzer brings its own streams
    options.max_body_bytes = 64 * 1024;
    options.max_call = std::chrono::seconds(5);
    options.check_host = true;
    options.allowed_hosts = {"sightline.lab"};
    gateway = std::make_unique<HttpGateway>(
        server->InProcessChannel(grpc::ChannelArguments()), metrics,
        [] {
          return HttpGateway::Readiness{true, {}};
        },
        options);
  }
  sightline::v1::RecognitionService::Service unimplemented;
  std::unique_ptr<grpc::Server> server;
  sightline::server::Metrics metrics;
  std::unique_ptr<HttpGateway> gateway;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Backend* backend = new Backend();
  int fds[2];
  // The server side non-blocking, as HttpListener accepts it.
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) std::abort();
  fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
  // The client: sends the input, closes its sending side, reads every answer.
  std::string answers;
  std::thread client([&] {
    size_t sent = 0;
    while (sent < size) {
      const ssize_t n = ::send(fds[1], data + sent, size - sent, MSG_NOSIGNAL);
      if (n <= 0) break;
      sent += static_cast<size_t>(n);
    }
    ::shutdown(fds[1], SHUT_WR);
    char buffer[4096];
    for (ssize_t n; (n = ::recv(fds[1], buffer, sizeof buffer, 0)) > 0;)
      answers.append(buffer, static_cast<size_t>(n));
  });
  HttpStream::Limits limits;
  limits.head_timeout = std::chrono::milliseconds(200);
  limits.io_timeout = std::chrono::milliseconds(200);
  {
    HttpStream stream(fds[0], nullptr, limits);
    backend->gateway->ServeConnection(stream);
  }
  ::shutdown(fds[0], SHUT_RDWR);
  client.join();
  ::close(fds[0]);
  ::close(fds[1]);
  if (!answers.empty() && answers.rfind("HTTP/1.1 ", 0) != 0) std::abort();
  return 0;
}
