#pragma once
// A transparent TCP relay on 127.0.0.1 in front of a server port: every
// byte is passed on unchanged, and the relay counts how many went from the
// clients to the server. Tests use the count to act at a known point of a
// stream (e.g. kill a client once it has sent a few MB of an upload)
// without sleeping. It is plumbing, not a stand-in for anything we ship.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace sightline::integration {

class TcpRelay {
 public:
  explicit TcpRelay(int target_port);
  ~TcpRelay();  // stops and closes every connection
  TcpRelay(const TcpRelay&) = delete;
  TcpRelay& operator=(const TcpRelay&) = delete;

  int port() const { return port_; }
  std::uint64_t client_bytes() const { return client_bytes_.load(); }

 private:
  void AcceptLoop();
  void Pump(int client, int server);

  int target_port_;
  int listener_ = -1;
  int port_ = 0;
  int wake_[2] = {-1, -1};  // a pipe; closing its write end stops every thread
  std::atomic<std::uint64_t> client_bytes_{0};
  std::mutex mutex_;
  std::vector<std::thread> threads_;
  std::thread acceptor_;
};

}  // namespace sightline::integration
