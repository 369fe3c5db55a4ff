#pragma once
// Every RPC the gRPC server answers (its own and the HTTP gateway's) passes
// here, so no handler repeats it: the call is tagged with its method for
// AccessControl::Check, and when its status is sent it is counted in
// Metrics (method, code, transport, time) and, for sightline.v1 methods,
// logged as one "rpc" line (method, code, ms, error). Failed
// authentications are logged once per client address and burst.

#include <grpcpp/server_context.h>
#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <string>
#include <string_view>

#include "server/logger.h"
#include "server/metrics.h"

namespace sightline::server {

// Metadata keys the HTTP gateway sets on the calls it forwards: the
// transport, and the HTTP client's address.
inline constexpr char kTransportMetadata[] = "x-sightline-transport";
inline constexpr char kClientAddressMetadata[] = "x-sightline-client-address";

// The method of a call that passed the interceptor,
// "/sightline.v1.ModelService/Learn"; empty for one that did not.
std::string_view CalledMethod(const grpc::ServerContext& context);

// The address the call came from ("127.0.0.1", "::1"): the gRPC peer's, or
// for a call the HTTP gateway forwarded in process, its HTTP client's (the
// metadata is believed only from the in-process channel).
std::string ClientAddress(const grpc::ServerContextBase& context);

// Every refusal of AccessControl's authentication starts with this.
inline constexpr std::string_view kAuthorizationPrefix = "authorization: ";

class AuthFailureLog;

class RpcInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  RpcInterceptorFactory(Metrics& metrics, Logger& log);
  ~RpcInterceptorFactory() override;
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  Metrics& metrics_;
  Logger& log_;
  std::unique_ptr<AuthFailureLog> failures_;
};

}  // namespace sightline::server
