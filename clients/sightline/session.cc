#include "clients/sightline/session.h"

#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace sightline::cli {

int ExitCodeFor(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return kExitOk;
    case grpc::StatusCode::NOT_FOUND:
      return kExitNotFound;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::ALREADY_EXISTS:
      return kExitRejected;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return kExitUnavailable;
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return kExitDenied;
    default:
      return kExitServerError;
  }
}

CommandError RpcError(const grpc::Status& status) {
  return CommandError(ExitCodeFor(status.error_code()), StatusCodeName(status.error_code()),
                      status.error_message());
}

CommandError InputError(const std::string& message) {
  return CommandError(kExitUsage, "INVALID_INPUT", message);
}

std::string Session::ServerAddress() const {
  if (!options.server.empty()) return options.server;
  if (const char* env = std::getenv("SIGHTLINE_SERVER"); env != nullptr && *env != '\0') return env;
  return "localhost:50051";
}

std::shared_ptr<grpc::Channel> Session::Channel() {
  if (!channel_) {
    try {
      channel_ = clients::OpenChannel(ServerAddress(), options.security);
    } catch (const clients::ChannelSecurityError& e) {
      throw InputError(e.what());
    }
  }
  return channel_;
}

void Session::SetDeadline(grpc::ClientContext& context, bool bounded) const {
  if (!bounded && !options.timeout_given) return;
  const auto timeout = std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::duration<double>(options.timeout_s));
  context.set_deadline(std::chrono::system_clock::now() + timeout);
}

std::string ReadInputFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read file");
  return text.str();
}

namespace {

nlohmann::ordered_json JsonValue(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string text;
  const auto status = google::protobuf::util::MessageToJsonString(message, &text, options);
  if (!status.ok()) {
    throw CommandError(kExitServerError, "INTERNAL",
                       "cannot print the response as JSON: " + std::string(status.message()));
  }
  return nlohmann::ordered_json::parse(text);
}

}  // namespace

std::string ToJson(const google::protobuf::Message& message) {
  return JsonValue(message).dump(2) + "\n";
}

std::string ToJsonList(const std::string& field,
                       const std::vector<const google::protobuf::Message*>& messages) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto* message : messages) list.push_back(JsonValue(*message));
  return nlohmann::ordered_json{{field, std::move(list)}}.dump(2) + "\n";
}

std::string ErrorJson(const std::string& code, const std::string& message) {
  const nlohmann::ordered_json error = {{"error", {{"code", code}, {"message", message}}}};
  // Server messages are not guaranteed UTF-8; replace rather than fail.
  return error.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace sightline::cli
