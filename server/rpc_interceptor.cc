#include "server/rpc_interceptor.h"

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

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

// "ipv4:10.0.0.7:51234" → "10.0.0.7", "ipv6:[::1]:51234" → "::1".
std::string PeerAddress(const std::string& peer) {
  std::string_view address(peer);
  if (const size_t colon = address.find(':'); colon != std::string_view::npos)
    address.remove_prefix(colon + 1);
  if (address.starts_with('[')) {
    const size_t close = address.find(']');
    return std::string(
        address.substr(1, close == std::string_view::npos ? address.npos : close - 1));
  }
  return std::string(address.substr(0, address.rfind(':')));
}

}  // namespace

// Failed authentications: the first of a burst from one address is logged,
// the rest counted into the next line logged for it.
class AuthFailureLog {
 public:
  // Whether to log this one; `suppressed` is how many were left out since.
  bool ShouldLog(const std::string& address, std::chrono::steady_clock::time_point now,
                 int& suppressed) {
    std::lock_guard lock(mutex_);
    if (bursts_.size() >= kMaxAddresses) bursts_.clear();
    Burst& burst = bursts_[address];
    if (burst.logged.time_since_epoch().count() != 0 && now - burst.logged < kBurst) {
      ++burst.suppressed;
      return false;
    }
    suppressed = burst.suppressed;
    burst = {now, 0};
    return true;
  }

 private:
  static constexpr std::chrono::seconds kBurst{10};
  static constexpr std::size_t kMaxAddresses = 10000;
  struct Burst {
    std::chrono::steady_clock::time_point logged;
    int suppressed = 0;
  };
  std::mutex mutex_;
  std::map<std::string, Burst> bursts_;
};

namespace {

class RpcInterceptor final : public grpc::experimental::Interceptor {
 public:
  RpcInterceptor(Metrics& metrics, Logger& log, AuthFailureLog& failures,
                 grpc::experimental::ServerRpcInfo* info)
      : metrics_(metrics),
        log_(log),
        failures_(failures),
        info_(info),
        start_(std::chrono::steady_clock::now()) {}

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
    if (status.error_message().starts_with(kAuthorizationPrefix)) {
      const std::string address = ClientAddress(*info_->server_context());
      int suppressed = 0;
      if (!failures_.ShouldLog(address, std::chrono::steady_clock::now(), suppressed)) return;
      fields["client"] = address;
      if (suppressed > 0) fields["suppressed"] = suppressed;
    }
    if (status.ok() || status.error_code() == grpc::StatusCode::NOT_FOUND ||
        status.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
      log_.Info("rpc", std::move(fields));
    } else {
      log_.Warn("rpc", std::move(fields));
    }
  }

  Metrics& metrics_;
  Logger& log_;
  AuthFailureLog& failures_;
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

std::string ClientAddress(const grpc::ServerContextBase& context) {
  const std::string peer = context.peer();
  // The in-process channel's peer has no network scheme ("unknown").
  const bool network =
      peer.starts_with("ipv4:") || peer.starts_with("ipv6:") || peer.starts_with("unix:");
  if (!network) {
    const auto& metadata = context.client_metadata();
    if (auto it = metadata.find(kClientAddressMetadata); it != metadata.end())
      return std::string(it->second.data(), it->second.size());
    return "inproc";
  }
  return PeerAddress(peer);
}

RpcInterceptorFactory::RpcInterceptorFactory(Metrics& metrics, Logger& log)
    : metrics_(metrics), log_(log), failures_(std::make_unique<AuthFailureLog>()) {}

RpcInterceptorFactory::~RpcInterceptorFactory() = default;

grpc::experimental::Interceptor* RpcInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  return new RpcInterceptor(metrics_, log_, *failures_, info);
}

}  // namespace sightline::server
