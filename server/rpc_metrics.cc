#include "server/rpc_metrics.h"

#include <grpcpp/server_context.h>

#include <chrono>
#include <string_view>

#include "server/status_code_name.h"

namespace sightline::server {

namespace {

using grpc::experimental::InterceptionHookPoints;

// "/sightline.v1.RecognitionService/Recognize" → "RecognitionService/Recognize".
std::string_view ShortMethod(std::string_view method) {
  const size_t slash = method.rfind('/');
  if (slash == std::string_view::npos || slash == 0) return method;
  const size_t dot = method.rfind('.', slash);
  return method.substr(dot == std::string_view::npos ? 1 : dot + 1);
}

class RpcMetrics final : public grpc::experimental::Interceptor {
 public:
  RpcMetrics(Metrics& metrics, grpc::experimental::ServerRpcInfo* info)
      : metrics_(metrics), info_(info), start_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      std::string_view transport = "grpc";
      const auto& metadata = info_->server_context()->client_metadata();
      if (auto it = metadata.find(kTransportMetadata); it != metadata.end()) {
        transport = it->second == "http" ? "http" : "grpc";
      }
      metrics_.ObserveRpc(ShortMethod(info_->method()),
                          StatusCodeName(methods->GetSendStatus().error_code()), transport,
                          seconds);
    }
    methods->Proceed();
  }

 private:
  Metrics& metrics_;
  grpc::experimental::ServerRpcInfo* info_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

grpc::experimental::Interceptor* RpcMetricsFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  return new RpcMetrics(metrics_, info);
}

}  // namespace sightline::server
