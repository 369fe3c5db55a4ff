#pragma once
// Every RPC the gRPC server answers (its own and the HTTP gateway's) passes
// here, so no handler repeats it: the call is tagged with its method for
// AccessControl::Check, and when its status is sent it is counted in
// Metrics (method, code, transport, time) and, for sightline.v1 methods,
// logged as one "rpc" line (method, code, ms, error).

#include <grpcpp/server_context.h>
#include <grpcpp/support/server_interceptor.h>

#include <string_view>

#include "server/logger.h"
#include "server/metrics.h"

namespace sightline::server {

// Metadata key the HTTP gateway sets on the calls it forwards.
inline constexpr char kTransportMetadata[] = "x-sightline-transport";

// The method of a call that passed the interceptor,
// "/sightline.v1.ModelService/Learn"; empty for one that did not.
std::string_view CalledMethod(const grpc::ServerContext& context);

class RpcInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  RpcInterceptorFactory(Metrics& metrics, Logger& log) : metrics_(metrics), log_(log) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  Metrics& metrics_;
  Logger& log_;
};

}  // namespace sightline::server
