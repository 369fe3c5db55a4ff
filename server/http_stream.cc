#include "server/http_stream.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <openssl/err.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

#include "server/http_head.h"

namespace sightline::server {
namespace {

using Clock = std::chrono::steady_clock;

// Where a head ends: after its first empty line. A line ends at LF, with
// or without a CR before it, so that a head with bare LFs ends where a
// lenient parser would end it, and is refused (CheckHead) rather than
// waited on until it times out.
size_t EndOfHead(std::string_view text, size_t from) {
  for (size_t lf = text.find('\n', from); lf != std::string_view::npos;
       lf = text.find('\n', lf + 1)) {
    const std::string_view rest = text.substr(lf + 1);
    if (rest.starts_with('\n')) return lf + 2;
    if (rest.starts_with("\r\n")) return lf + 3;
  }
  return std::string_view::npos;
}

void AddressOf(const sockaddr_storage& address, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    const auto& in = reinterpret_cast<const sockaddr_in&>(address);
    inet_ntop(AF_INET, &in.sin_addr, text, sizeof text);
    port = ntohs(in.sin_port);
  } else if (address.ss_family == AF_INET6) {
    const auto& in6 = reinterpret_cast<const sockaddr_in6&>(address);
    inet_ntop(AF_INET6, &in6.sin6_addr, text, sizeof text);
    port = ntohs(in6.sin6_port);
  }
  ip = text;
}

}  // namespace

HttpStream::HttpStream(int fd, SSL* ssl, Limits limits) : fd_(fd), ssl_(ssl), limits_(limits) {}

HttpStream::Head HttpStream::ReadHead(std::chrono::milliseconds idle) {
  head_.erase(0, head_read_);
  head_read_ = 0;
  body_bytes_ = 0;
  chunks_.reset();
  // Until the first byte the connection is idle; from then on the head
  // has head_timeout to arrive whole.
  auto until = Clock::now() + idle;
  bool started = !head_.empty();
  if (started) until = Clock::now() + limits_.head_timeout;
  size_t searched = 0;
  while (true) {
    const size_t end = EndOfHead(head_, searched);
    if (end != std::string::npos) {
      if (end > limits_.max_head_bytes) return Head::kTooLarge;
      if (auto reason = CheckHead(std::string_view(head_).substr(0, end))) {
        malformed_ = std::move(*reason);
        return Head::kMalformed;
      }
      head_done_ = Clock::now();
      return Head::kRead;
    }
    if (head_.size() >= limits_.max_head_bytes) return Head::kTooLarge;
    // An end may start in the last two bytes ("\n\r" of "\n\r\n").
    searched = head_.size() < 2 ? 0 : head_.size() - 2;
    char buffer[4096];
    const size_t want = std::min(sizeof buffer, limits_.max_head_bytes - head_.size());
    const ssize_t n = Receive(buffer, want, until);
    if (n <= 0) {
      if (!started) return Head::kClosed;
      return Clock::now() >= until ? Head::kTimedOut : Head::kClosed;
    }
    if (!started) {
      started = true;
      until = Clock::now() + limits_.head_timeout;
    }
    head_.append(buffer, static_cast<size_t>(n));
  }
}

void HttpStream::Discard(size_t bytes) {
  chunks_.reset();
  char buffer[16 * 1024];
  while (bytes > 0) {
    const ssize_t n = read(buffer, std::min(bytes, sizeof buffer));
    if (n <= 0) return;
    bytes -= static_cast<size_t>(n);
  }
}

bool HttpStream::is_readable() const {
  if (head_read_ < head_.size()) return true;
  if (ssl_ != nullptr && SSL_pending(ssl_) > 0) return true;
  return WaitFor(Wait::kRead, Clock::now());
}

bool HttpStream::is_writable() const { return WaitFor(Wait::kWrite, Clock::now()); }

ssize_t HttpStream::read(char* ptr, size_t size) {
  ssize_t n = 0;
  if (head_read_ < head_.size()) {
    n = static_cast<ssize_t>(std::min(size, head_.size() - head_read_));
    std::copy_n(head_.data() + head_read_, n, ptr);
    head_read_ += static_cast<size_t>(n);
  } else {
    n = Receive(ptr, size, std::min(BodyDeadline(), Clock::now() + limits_.io_timeout));
    if (n > 0) body_bytes_ += static_cast<size_t>(n);
  }
  if (n > 0 && chunks_ && !chunks_->Feed({ptr, static_cast<size_t>(n)})) return -1;
  return n;
}

ssize_t HttpStream::write(const char* ptr, size_t size) {
  const auto until = Clock::now() + limits_.io_timeout;
  size_t written = 0;
  while (written < size) {
    if (ssl_ != nullptr) {
      const int n = SSL_write(ssl_, ptr + written,
                              static_cast<int>(std::min<size_t>(size - written, 1 << 30)));
      if (n > 0) {
        written += static_cast<size_t>(n);
        continue;
      }
      const int error = SSL_get_error(ssl_, n);
      ERR_clear_error();
      if (error == SSL_ERROR_WANT_WRITE && WaitFor(Wait::kWrite, until)) continue;
      if (error == SSL_ERROR_WANT_READ && WaitFor(Wait::kRead, until)) continue;
      return -1;
    }
    const ssize_t n = ::send(fd_, ptr + written, size - written, MSG_NOSIGNAL);
    if (n > 0) {
      written += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && WaitFor(Wait::kWrite, until))
      continue;
    return -1;
  }
  return static_cast<ssize_t>(written);
}

void HttpStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (getpeername(fd_, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    AddressOf(address, ip, port);
}

void HttpStream::get_local_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) == 0)
    AddressOf(address, ip, port);
}

bool HttpStream::WaitFor(Wait direction, Clock::time_point until) const {
  pollfd p{fd_, static_cast<short>(direction == Wait::kRead ? POLLIN : POLLOUT), 0};
  while (true) {
    // Rounded up: a wait that ends returns at or after `until`, which is how
    // ReadHead tells a timeout from a closed connection.
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now());
    const int n = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, left.count())));
    if (n < 0 && errno == EINTR) continue;
    // A hang-up or error also counts as ready: the next call reports it.
    return n > 0;
  }
}

ssize_t HttpStream::Receive(char* ptr, size_t size, Clock::time_point until) {
  while (true) {
    if (ssl_ != nullptr) {
      const int n = SSL_read(ssl_, ptr, static_cast<int>(std::min<size_t>(size, 1 << 30)));
      if (n > 0) return n;
      const int error = SSL_get_error(ssl_, n);
      ERR_clear_error();
      if (error == SSL_ERROR_WANT_READ && WaitFor(Wait::kRead, until)) continue;
      if (error == SSL_ERROR_WANT_WRITE && WaitFor(Wait::kWrite, until)) continue;
      return -1;
    }
    const ssize_t n = ::recv(fd_, ptr, size, 0);
    if (n > 0) return n;
    if (n == 0) return -1;
    if (errno == EINTR) continue;
    if ((errno == EAGAIN || errno == EWOULDBLOCK) && WaitFor(Wait::kRead, until)) continue;
    return -1;
  }
}

Clock::time_point HttpStream::BodyDeadline() const {
  const auto allowance = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(static_cast<double>(body_bytes_) / limits_.min_body_rate));
  return head_done_ + limits_.head_timeout + allowance;
}

}  // namespace sightline::server
