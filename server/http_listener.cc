#include "server/http_listener.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/err.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <memory>

#include "requests/http_transcoder.h"

namespace sightline::server {
namespace {

using Clock = std::chrono::steady_clock;

// What a connection over a cap gets before it is closed.
const std::string& BusyResponse() {
  static const std::string response = [] {
    const std::string body =
        requests::ErrorJson({grpc::StatusCode::RESOURCE_EXHAUSTED,
                             "connections: too many open, in all or from this client "
                             "(--http-max-connections, --http-max-connections-per-client); "
                             "retry later"});
    return "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
           "Connection: close\r\nRetry-After: 1\r\nContent-Length: " +
           std::to_string(body.size()) + "\r\n\r\n" + body;
  }();
  return response;
}

// Splits "host:port" ("[::1]:80" too); false if it is not of that form.
bool SplitListen(const std::string& listen, std::string& host, std::string& port) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size()) return false;
  host = listen.substr(0, colon);
  port = listen.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  return port.find_first_not_of("0123456789") == std::string::npos && port.size() <= 5 &&
         std::stoi(port) <= 65535;
}

int BindListening(const std::string& host, const std::string& port) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found) != 0)
    return -1;
  std::unique_ptr<addrinfo, decltype(&freeaddrinfo)> addresses(found, freeaddrinfo);
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    const int on = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, 128) == 0) return fd;
    ::close(fd);
  }
  return -1;
}

int BoundPort(int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) return 0;
  if (address.ss_family == AF_INET)
    return ntohs(reinterpret_cast<const sockaddr_in&>(address).sin_port);
  return ntohs(reinterpret_cast<const sockaddr_in6&>(address).sin6_port);
}

std::string ClientAddress(const sockaddr_storage& address) {
  char text[INET6_ADDRSTRLEN] = {};
  if (address.ss_family == AF_INET) {
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in&>(address).sin_addr, text, sizeof text);
  } else if (address.ss_family == AF_INET6) {
    inet_ntop(AF_INET6, &reinterpret_cast<const sockaddr_in6&>(address).sin6_addr, text,
              sizeof text);
  }
  return text;
}

// Completes the TLS handshake on a non-blocking socket by `until`.
bool Handshake(SSL* ssl, int fd, Clock::time_point until) {
  while (true) {
    const int n = SSL_accept(ssl);
    if (n == 1) return true;
    const int error = SSL_get_error(ssl, n);
    ERR_clear_error();
    short events = 0;
    if (error == SSL_ERROR_WANT_READ) events = POLLIN;
    if (error == SSL_ERROR_WANT_WRITE) events = POLLOUT;
    if (events == 0) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, events, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
  }
}

}  // namespace

HttpListener::HttpListener(Options options, Serve serve, Refused refused)
    : options_(std::move(options)), serve_(std::move(serve)), refused_(std::move(refused)) {}

HttpListener::~HttpListener() {
  Stop();
  if (tls_ != nullptr) SSL_CTX_free(tls_);
}

int HttpListener::Start(std::string& error) {
  if (options_.configure_tls) {
    tls_ = SSL_CTX_new(TLS_server_method());
    if (tls_ == nullptr || !options_.configure_tls(*tls_)) {
      error = "the HTTPS server could not be set up with the TLS certificate and key";
      return 0;
    }
  }
  std::string host, port;
  if (!SplitListen(options_.listen, host, port)) {
    error = "--http-listen: expected host:port, got '" + options_.listen + "'";
    return 0;
  }
  listen_fd_ = BindListening(host, port);
  if (listen_fd_ < 0) {
    error = "--http-listen: cannot listen on '" + options_.listen + "'";
    return 0;
  }
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  accepting_ = std::thread([this] { Accept(); });
  return BoundPort(listen_fd_);
}

void HttpListener::Stop() {
  if (!accepting_.joinable()) return;
  const uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof one) < 0) {
    // The accept loop also wakes at least once a second (see Accept).
  }
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  accepting_.join();
  ::close(listen_fd_);
  ::close(wake_fd_);
  std::unique_lock lock(mutex_);
  // Wakes every connection thread out of its wait; each then closes its own.
  for (const int fd : open_) ::shutdown(fd, SHUT_RDWR);
  all_closed_.wait(lock, [this] { return open_.empty(); });
}

void HttpListener::Accept() {
  pollfd waits[2] = {{listen_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
  while (true) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
    }
    if (::poll(waits, 2, 1000) <= 0 || (waits[1].revents & POLLIN) != 0) continue;
    sockaddr_storage address{};
    socklen_t length = sizeof address;
    const int fd = accept4(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length,
                           SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      // Out of descriptors: let the backlog wait instead of spinning.
      if (errno == EMFILE || errno == ENFILE)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const std::string client = ClientAddress(address);
    bool admitted = false;
    {
      std::lock_guard lock(mutex_);
      int& from_client = per_client_[client];
      admitted = !stopping_ && static_cast<int>(open_.size()) < options_.max_connections &&
                 from_client < options_.max_connections_per_client;
      if (admitted) {
        ++from_client;
        open_.insert(fd);
      } else if (from_client == 0) {
        per_client_.erase(client);
      }
    }
    if (!admitted) {
      // Best effort, without waiting: the socket is non-blocking.
      (void)!::send(fd, BusyResponse().data(), BusyResponse().size(), MSG_NOSIGNAL);
      ::close(fd);
      if (refused_) refused_();
      continue;
    }
    const int on = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
    std::thread([this, fd, client] { Run(fd, client); }).detach();
  }
}

void HttpListener::Run(int fd, const std::string& client) {
  SSL* ssl = nullptr;
  bool ready = true;
  if (tls_ != nullptr) {
    ssl = SSL_new(tls_);
    ready = ssl != nullptr && SSL_set_fd(ssl, fd) == 1 &&
            Handshake(ssl, fd, Clock::now() + options_.handshake_timeout);
  }
  if (ready) {
    HttpStream stream(fd, ssl, options_.stream);
    serve_(stream);
    if (ssl != nullptr) SSL_shutdown(ssl);
  }
  if (ssl != nullptr) SSL_free(ssl);
  ERR_clear_error();
  std::lock_guard lock(mutex_);
  ::close(fd);
  open_.erase(fd);
  if (--per_client_[client] == 0) per_client_.erase(client);
  // Notified under the lock: once Stop sees no connection it may destroy
  // this object, and this thread touches nothing of it after unlocking.
  all_closed_.notify_all();
}

}  // namespace sightline::server
