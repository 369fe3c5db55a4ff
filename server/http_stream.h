#pragma once
// One HTTP connection as the stream cpp-httplib parses requests from and
// writes responses to, over a plain socket or a TLS session. It owns the
// time limits a slow or stalled client meets, so that no client can hold
// the connection's thread longer than its limits allow:
//  - a request's head (request line and headers) must arrive whole within
//    `head_timeout` and `max_head_bytes`;
//  - its body must keep up `min_body_rate` on average after a grace of
//    `head_timeout` (a trickle of bytes does not keep it alive);
//  - no read or write waits longer than `io_timeout` for the peer.
// It also refuses a head that is not strict HTTP/1.1 (CheckHead), and with
// CheckChunkFraming fails the read that breaks a chunked body's framing.

#include <httplib.h>
#include <openssl/ssl.h>

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>

#include "server/http_chunks.h"

namespace sightline::server {

class HttpStream final : public httplib::Stream {
 public:
  struct Limits {
    std::chrono::milliseconds head_timeout{10'000};
    size_t max_head_bytes = 64 * 1024;
    double min_body_rate = 64 * 1024;  // bytes per second, on average
    std::chrono::milliseconds io_timeout{10'000};
  };
  enum class Head { kRead, kClosed, kTimedOut, kTooLarge, kMalformed };

  // `ssl` null: plain TCP. The stream neither owns nor closes `fd` or `ssl`.
  HttpStream(int fd, SSL* ssl, Limits limits);

  // Waits up to `idle` for the next request and reads its head into the
  // stream's buffer (httplib then reads it from there, then the body from
  // the connection). kClosed: the peer closed or sent nothing in time.
  // kMalformed: not a strict request head, for the reason `malformed()`.
  Head ReadHead(std::chrono::milliseconds idle);
  const std::string& malformed() const { return malformed_; }
  // From the next byte read on, the current request's body is chunked: a
  // read that breaks its framing fails, as does every read after it.
  void CheckChunkFraming() { chunks_.emplace(); }
  // Reads and drops up to `bytes` more, within the body's time limits,
  // whatever their framing.
  void Discard(size_t bytes);

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return fd_; }

 private:
  enum class Wait { kRead, kWrite };
  // Waits until the connection can make progress in `direction`, at most
  // until `until`; false on timeout or error.
  bool WaitFor(Wait direction, std::chrono::steady_clock::time_point until) const;
  // One read from the connection; -1 on error, timeout or end of stream.
  ssize_t Receive(char* ptr, size_t size, std::chrono::steady_clock::time_point until);
  std::chrono::steady_clock::time_point BodyDeadline() const;

  int fd_;
  SSL* ssl_;
  Limits limits_;
  std::string head_;      // the current request's head, and any bytes after it
  size_t head_read_ = 0;  // how much of head_ httplib has taken
  std::chrono::steady_clock::time_point head_done_;
  size_t body_bytes_ = 0;  // read from the connection after the head
  std::string malformed_;
  std::optional<ChunkFraming> chunks_;  // set while a chunked body is read
};

}  // namespace sightline::server
