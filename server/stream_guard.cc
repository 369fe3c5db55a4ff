#include "server/stream_guard.h"

#include <algorithm>

namespace sightline::server {

StreamGuard::StreamGuard(Options options) : options_(options), watchdog_([this] { Watch(); }) {}

StreamGuard::~StreamGuard() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  watchdog_.join();
}

std::unique_ptr<StreamGuard::Lease> StreamGuard::Open(const grpc::ServerContext& context,
                                                      Limits limits, grpc::Status& refused) {
  std::lock_guard lock(mutex_);
  if (static_cast<int>(open_.size()) >= options_.max_streams) {
    refused = {grpc::StatusCode::RESOURCE_EXHAUSTED,
               "streams: " + std::to_string(options_.max_streams) + " " +
                   std::string(options_.what) + " are open, the server's limit (" +
                   std::string(options_.flag) + "); retry later"};
    return nullptr;
  }
  const auto now = Clock::now();
  const uint64_t id = next_id_++;
  open_.emplace(id, Entry{&context, limits, now, now});
  return std::unique_ptr<Lease>(new Lease(*this, id));
}

int StreamGuard::open() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(open_.size());
}

StreamGuard::Lease::~Lease() {
  std::lock_guard lock(guard_.mutex_);
  guard_.open_.erase(id_);
}

void StreamGuard::Lease::Touch() {
  std::lock_guard lock(guard_.mutex_);
  guard_.open_.at(id_).last_seen = Clock::now();
}

StreamGuard::Ended StreamGuard::Lease::ended() const {
  std::lock_guard lock(guard_.mutex_);
  return guard_.open_.at(id_).ended;
}

void StreamGuard::Watch() {
  // Checks a few times per idle period: a stalled stream ends at most a
  // quarter period late.
  const auto period = std::clamp<Clock::duration>(options_.idle / 4, std::chrono::milliseconds(50),
                                                  std::chrono::seconds(1));
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, period, [this] { return stopping_; })) {
    const auto now = Clock::now();
    for (auto& [id, entry] : open_) {
      if (entry.limits != Limits::kIdleAndTime || entry.ended != Ended::kNo) continue;
      if (now - entry.started > options_.max_call) {
        entry.ended = Ended::kTime;
      } else if (now - entry.last_seen > options_.idle) {
        entry.ended = Ended::kIdle;
      } else {
        continue;
      }
      // The handler's blocked Read returns false; the lease stays until
      // the handler returns, so the context is still alive here.
      entry.context->TryCancel();
    }
  }
}

}  // namespace sightline::server
