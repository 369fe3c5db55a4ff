#pragma once
// How long a call may run: until the client's deadline, and never longer
// than the server's --max-call-seconds, so a client that sets no deadline
// cannot hold a handler (or an upload stream) open for ever. Handlers check
// it between units of work: per category recognized, per message read.

#include <grpcpp/server_context.h>

#include <chrono>

namespace sightline::server {

class CallBudget {
 public:
  CallBudget(const grpc::ServerContext& context, std::chrono::seconds cap);

  // OK while the call may go on; CANCELLED once the client gave up or its
  // deadline passed, DEADLINE_EXCEEDED naming --max-call-seconds once the
  // server's cap did.
  grpc::Status Check() const;

 private:
  const grpc::ServerContext& context_;
  std::chrono::seconds cap_;
  std::chrono::steady_clock::time_point ends_;
};

}  // namespace sightline::server
