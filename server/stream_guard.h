#pragma once
// Streaming calls hold a server thread each for as long as they last, and
// a blocked Read cannot time out by itself. StreamGuard caps how many are
// open at once (--max-streams) and cancels, from a watchdog thread, a
// stream whose client has gone quiet (--stream-idle-seconds) or that runs
// past its time cap (--max-call-seconds).

#include <grpcpp/server_context.h>
#include <grpcpp/support/status.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

namespace sightline::server {

class StreamGuard {
 public:
  struct Options {
    int max_streams = 64;
    std::chrono::milliseconds idle{30'000};
    std::chrono::milliseconds max_call{300'000};
    // What a refusal calls the streams and the flag that caps them.
    std::string_view what = "streaming calls";
    std::string_view flag = "--max-streams";
  };
  // What ends a stream besides its client.
  enum class Limits {
    kIdleAndTime,  // client-streaming calls: the client must keep sending
    kNone,         // server-streaming calls whose length the server bounds
  };
  enum class Ended { kNo, kIdle, kTime };

  // A registered stream; unregisters when destroyed.
  class Lease {
   public:
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    // The client sent something: the idle clock starts again.
    void Touch();
    // Whether (and why) the guard cancelled the call.
    Ended ended() const;

   private:
    friend class StreamGuard;
    Lease(StreamGuard& guard, uint64_t id) : guard_(guard), id_(id) {}
    StreamGuard& guard_;
    uint64_t id_;
  };

  explicit StreamGuard(Options options);
  ~StreamGuard();
  StreamGuard(const StreamGuard&) = delete;
  StreamGuard& operator=(const StreamGuard&) = delete;

  // Registers the call of `context`; null, with `refused` set to
  // RESOURCE_EXHAUSTED naming Options::flag, when all places are taken.
  std::unique_ptr<Lease> Open(const grpc::ServerContext& context, Limits limits,
                              grpc::Status& refused);

  int open() const;  // streams registered now

 private:
  using Clock = std::chrono::steady_clock;
  struct Entry {
    const grpc::ServerContext* context;
    Limits limits;
    Clock::time_point started;
    Clock::time_point last_seen;
    Ended ended = Ended::kNo;
  };
  void Watch();

  Options options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<uint64_t, Entry> open_;
  uint64_t next_id_ = 0;
  bool stopping_ = false;
  std::thread watchdog_;
};

}  // namespace sightline::server
