#pragma once
// How every client (the `sightline` CLI, sightline-sim, bench/grpc_load)
// secures its channel to sightlined: the --ca-file, --cert, --key, --tls and
// --token options, the gRPC channel credentials they select and the bearer
// token sent with every call.

#include <grpcpp/channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <stdexcept>
#include <string>

namespace sightline::clients {

struct ChannelSecurity {
  std::string ca_file;    // --ca-file: TLS, trusting the CA certificates in this PEM file
  std::string cert_file;  // --cert: PEM client certificate for mTLS, with key_file
  std::string key_file;   // --key: PEM private key of cert_file
  bool tls = false;       // --tls: TLS trusting the system's roots (when no ca_file)
  std::string token;      // --token or SIGHTLINE_TOKEN: "sl_<id>_<key>", sent as a bearer token

  // Whether any option asks for TLS; false means plaintext.
  bool uses_tls() const { return tls || !ca_file.empty() || !cert_file.empty(); }
};

// A bad combination of options or a file that cannot be read; what() names
// the option and the file. Clients report it as a usage error.
class ChannelSecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Adds --ca-file, --cert, --key, --tls and --token to `app`, writing to
// `security`.
void AddChannelSecurityOptions(CLI::App& app, ChannelSecurity& security);

// Plaintext credentials when no option is set, else SSL credentials with the
// files read now. Throws ChannelSecurityError.
std::shared_ptr<grpc::ChannelCredentials> MakeChannelCredentials(const ChannelSecurity& security);

// A channel to `target` with MakeChannelCredentials(security) that sends
// "authorization: Bearer <token>" with every call when a token is set
// (plaintext too: the server refuses tokens only where auth is off), and
// takes answers of up to 1 GiB: gRPC's default of 4 MB is less than a
// prediction at the server's largest pose budget. Throws ChannelSecurityError.
std::shared_ptr<grpc::Channel> OpenChannel(const std::string& target,
                                           const ChannelSecurity& security,
                                           const grpc::ChannelArguments& arguments = {});

}  // namespace sightline::clients
