#include "clients/channel_credentials.h"

#include <grpcpp/security/credentials.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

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

}  // namespace sightline::clients
