#include "clients/channel_credentials.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/client_interceptor.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

namespace sightline::clients {
namespace {

// The whole file; a file without a PEM block is refused here, as gRPC would
// only report a failed handshake.
std::string ReadPem(const std::string& option, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ChannelSecurityError(option + " " + path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ChannelSecurityError(option + " " + path + ": cannot read");
  if (text.str().find("-----BEGIN ") == std::string::npos)
    throw ChannelSecurityError(option + " " + path + ": not a PEM file");
  return text.str();
}

}  // namespace

void AddChannelSecurityOptions(CLI::App& app, ChannelSecurity& security) {
  app.add_option("--ca-file", security.ca_file,
                 "TLS: trust the server certificate if signed by a CA in this PEM file");
  app.add_option("--cert", security.cert_file,
                 "PEM client certificate for servers that require one (mTLS), with --key");
  app.add_option("--key", security.key_file, "PEM private key of --cert");
  app.add_flag("--tls", security.tls, "TLS trusting the system's CA certificates (no --ca-file)");
  app.add_option("--token", security.token,
                 "bearer token (sightline admin token create) sent with every call")
      ->envname("SIGHTLINE_TOKEN");
}

std::shared_ptr<grpc::ChannelCredentials> MakeChannelCredentials(const ChannelSecurity& security) {
  if (security.cert_file.empty() != security.key_file.empty())
    throw ChannelSecurityError(security.cert_file.empty() ? "--key needs --cert"
                                                          : "--cert needs --key");
  if (!security.uses_tls()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions options;
  if (!security.ca_file.empty()) options.pem_root_certs = ReadPem("--ca-file", security.ca_file);
  if (!security.cert_file.empty()) {
    options.pem_cert_chain = ReadPem("--cert", security.cert_file);
    options.pem_private_key = ReadPem("--key", security.key_file);
  }
  return grpc::SslCredentials(options);
}

namespace {

// Adds the authorization header to a call's initial metadata. gRPC's call
// credentials would do this too, but it refuses to send them over
// plaintext, which loopback deployments and tests use.
class BearerToken final : public grpc::experimental::Interceptor {
 public:
  explicit BearerToken(std::string header) : header_(std::move(header)) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      methods->GetSendInitialMetadata()->insert({"authorization", header_});
    }
    methods->Proceed();
  }

 private:
  const std::string header_;
};

class BearerTokenFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenFactory(std::string token) : header_("Bearer " + std::move(token)) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo*) override {
    return new BearerToken(header_);
  }

 private:
  const std::string header_;
};

}  // namespace

std::shared_ptr<grpc::Channel> OpenChannel(const std::string& target,
                                           const ChannelSecurity& security,
                                           const grpc::ChannelArguments& given) {
  std::shared_ptr<grpc::ChannelCredentials> credentials = MakeChannelCredentials(security);
  grpc::ChannelArguments arguments = given;
  arguments.SetMaxReceiveMessageSize(1 << 30);
  if (security.token.empty()) return grpc::CreateCustomChannel(target, credentials, arguments);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> creators;
  creators.push_back(std::make_unique<BearerTokenFactory>(security.token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(target, credentials, arguments,
                                                                 std::move(creators));
}

}  // namespace sightline::clients
