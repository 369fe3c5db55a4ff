#pragma once
// One log line per finished RPC: method, status code, duration.

#include <grpcpp/support/status.h>

#include <chrono>
#include <string>

#include "server/logger.h"
#include "server/status_code_name.h"

namespace sightline::server {

class RpcLog {
 public:
  RpcLog(Logger& log, const char* method)
      : log_(log), method_(method), start_(std::chrono::steady_clock::now()) {}

  // Logs and passes the status through: `return rpc.Done(status);`
  grpc::Status Done(grpc::Status status) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
            .count();
    nlohmann::json fields = {
        {"method", method_}, {"code", StatusCodeName(status.error_code())}, {"ms", ms}};
    if (!status.ok()) fields["error"] = status.error_message();
    if (status.ok() || status.error_code() == grpc::StatusCode::NOT_FOUND ||
        status.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
      log_.Info("rpc", std::move(fields));
    } else {
      log_.Warn("rpc", std::move(fields));
    }
    return status;
  }

 private:
  Logger& log_;
  const char* method_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sightline::server
