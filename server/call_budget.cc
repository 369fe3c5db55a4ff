#include "server/call_budget.h"

#include <string>

namespace sightline::server {

CallBudget::CallBudget(const grpc::ServerContext& context, std::chrono::seconds cap)
    : context_(context), cap_(cap), ends_(std::chrono::steady_clock::now() + cap) {}

grpc::Status CallBudget::Check() const {
  if (context_.IsCancelled()) return {grpc::StatusCode::CANCELLED, "cancelled by the client"};
  if (std::chrono::steady_clock::now() >= ends_) {
    return {grpc::StatusCode::DEADLINE_EXCEEDED,
            "the call ran longer than the server allows (--max-call-seconds " +
                std::to_string(cap_.count()) + ")"};
  }
  return grpc::Status::OK;
}

}  // namespace sightline::server
