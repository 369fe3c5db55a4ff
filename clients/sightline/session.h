#pragma once
// What every command of the `sightline` CLI shares: the global flags, the
// channel to the server, the exit codes, and how a failure ends a command.

#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "clients/channel_credentials.h"
#include "requests/status_code_name.h"

namespace sightline::cli {

// The CLI's exit codes (docs/cli.md); scripts depend on them.
enum ExitCode {
  kExitOk = 0,
  kExitServerError = 1,  // any server error not listed below
  kExitUsage = 2,        // bad command line, unreadable or malformed input file
  kExitNotFound = 3,
  kExitRejected = 4,     // INVALID_ARGUMENT, FAILED_PRECONDITION, ALREADY_EXISTS
  kExitUnavailable = 5,  // UNAVAILABLE, DEADLINE_EXCEEDED
  kExitJobFailed = 6,    // the learning job ended FAILED or CANCELLED
  kExitDenied = 7,       // UNAUTHENTICATED, PERMISSION_DENIED
};

// Ends the running command. `code` is the gRPC code name for server errors
// (e.g. "NOT_FOUND") and "INVALID_INPUT" for input files; what() is the
// message printed after it.
class CommandError : public std::runtime_error {
 public:
  CommandError(int exit_code, std::string code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code), code_(std::move(code)) {}
  int exit_code() const { return exit_code_; }
  const std::string& code() const { return code_; }
  // With --json, whether the command already printed its stdout document
  // (a failed job prints the Job), so no error document follows.
  bool json_printed() const { return json_printed_; }
  CommandError& set_json_printed() {
    json_printed_ = true;
    return *this;
  }

 private:
  int exit_code_;
  std::string code_;
  bool json_printed_ = false;
};

using requests::StatusCodeName;
int ExitCodeFor(grpc::StatusCode code);
// The error to throw for a failed RPC.
CommandError RpcError(const grpc::Status& status);
// The error to throw for an unreadable or malformed input file; the message
// names the file.
CommandError InputError(const std::string& message);

struct GlobalOptions {
  std::string server;  // HOST:PORT; resolved from SIGHTLINE_SERVER or the default when empty
  bool json = false;
  double timeout_s = 30;
  bool timeout_given = false;         // bounds the learning wait too, which is otherwise unbounded
  clients::ChannelSecurity security;  // --ca-file, --cert, --key, --tls
};

// The state of one CLI run: global options, a lazily opened channel, and the
// command the parser selected.
class Session {
 public:
  GlobalOptions options;
  std::string command;           // set by the selected subcommand, e.g. "upload"
  std::function<void()> action;  // runs it; throws CommandError on failure

  // The server address the flags and environment select.
  std::string ServerAddress() const;
  // Throws InputError for an unreadable --ca-file, --cert or --key.
  std::shared_ptr<grpc::Channel> Channel();
  // Sets the per-RPC deadline of `context`; `bounded` false leaves it
  // without one unless --timeout was given (the learning wait).
  void SetDeadline(grpc::ClientContext& context, bool bounded = true) const;

 private:
  std::shared_ptr<grpc::Channel> channel_;
};

// Reads a whole input file; throws InputError naming it.
std::string ReadInputFile(const std::string& path);

// A message in protobuf's JSON mapping (lowerCamelCase names, default values
// printed), indented.
std::string ToJson(const google::protobuf::Message& message);
// {"<field>": [m1, m2, ...]}: several messages as one JSON document.
std::string ToJsonList(const std::string& field,
                       const std::vector<const google::protobuf::Message*>& messages);
// {"error": {"code": ..., "message": ...}}.
std::string ErrorJson(const std::string& code, const std::string& message);

}  // namespace sightline::cli
