#pragma once
// Records every RPC the gRPC server answers (its own and the HTTP gateway's)
// in Metrics: method, status code, transport and time to the status.

#include <grpcpp/support/server_interceptor.h>

#include "server/metrics.h"

namespace sightline::server {

// Metadata key the HTTP gateway sets on the calls it forwards.
inline constexpr char kTransportMetadata[] = "x-sightline-transport";

class RpcMetricsFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RpcMetricsFactory(Metrics& metrics) : metrics_(metrics) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  Metrics& metrics_;
};

}  // namespace sightline::server
