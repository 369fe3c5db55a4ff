#include "server/rpc_interceptor.h"

#include <chrono>
#include <map>

#include "requests/status_code_name.h"

namespace sightline::server {

namespace {

using grpc::experimental::InterceptionHookPoints;

// The tag's key in the call's client metadata. Upper case: no client can
// send it (gRPC and HTTP/2 allow lower-case keys only), and any entry under
// it is replaced before the tag is set.
constexpr std::string_view kMethodTag = "Sightline-Method";

// "/sightline.v1.RecognitionService/Recognize" → "RecognitionService/Recognize".
std::string_view ShortMethod(std::string_view method) {
  const size_t slash = method.rfind('/');
  if (slash == std::string_view::npos || slash == 0) return method;
  const size_t dot = method.rfind('.', slash);
  return method.substr(dot == std::string_view::npos ? 1 : dot + 1);
}

class RpcInterceptor final : public grpc::experimental::Interceptor {
 public:
  RpcInterceptor(Metrics& metrics, Logger& log, grpc::experimental::ServerRpcInfo* info)
      : metrics_(metrics), log_(log), info_(info), start_(std::chrono::steady_clock::now()) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      // The map is the call's client_metadata(); the method name lives as
      // long as the server.
      std::multimap<grpc::string_ref, grpc::string_ref>& metadata =
          *methods->GetRecvInitialMetadata();
      metadata.erase(grpc::string_ref(kMethodTag.data(), kMethodTag.size()));
      metadata.emplace(grpc::string_ref(kMethodTag.data(), kMethodTag.size()),
                       grpc::string_ref(info_->method()));
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      Finished(methods->GetSendStatus());
    }
    methods->Proceed();
  }

 private:
  void Finished(const grpc::Status& status) {
    const auto took = std::chrono::steady_clock::now() - start_;
    std::string_view transport = "grpc";
    const auto& metadata = info_->server_context()->client_metadata();
    if (auto it = metadata.find(kTransportMetadata); it != metadata.end()) {
      transport = it->second == "http" ? "http" : "grpc";
    }
    const std::string_view method = info_->method();
    const std::string code = requests::StatusCodeName(status.error_code());
    metrics_.ObserveRpc(ShortMethod(method), code, transport,
                        std::chrono::duration<double>(took).count());
    if (!method.starts_with("/sightline.v1.")) return;  // health checks, reflection
    nlohmann::json fields = {{"method", std::string(method.substr(method.rfind('/') + 1))},
                             {"code", code},
                             {"ms", std::chrono::duration<double, std::milli>(took).count()}};
    if (!status.ok()) fields["error"] = status.error_message();
    if (status.ok() || status.error_code() == grpc::StatusCode::NOT_FOUND ||
        status.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
      log_.Info("rpc", std::move(fields));
    } else {
      log_.Warn("rpc", std::move(fields));
    }
  }

  Metrics& metrics_;
  Logger& log_;
  grpc::experimental::ServerRpcInfo* info_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

std::string_view CalledMethod(const grpc::ServerContext& context) {
  const auto& metadata = context.client_metadata();
  const auto found = metadata.find(grpc::string_ref(kMethodTag.data(), kMethodTag.size()));
  if (found == metadata.end()) return {};
  return {found->second.data(), found->second.size()};
}

grpc::experimental::Interceptor* RpcInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  return new RpcInterceptor(metrics_, log_, info);
}

}  // namespace sightline::server
