// libFuzzer target: the HTTP/JSON mapping of the API (requests/http_transcoder.h).
// The input is "<path>\n<body>": the path goes through ResolveHttpMethod;
// if it names a method, the body goes through JsonToRequests as that
// method's request (an object, or for UploadDemonstration an array of them),
// and the body's bytes also as a serialized response through ResponseToJson.
// Every answer is a status; the error JSON of any message (invalid UTF-8
// included) must parse back. Any exception, crash or sanitizer report is a
// finding.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "requests/http_transcoder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t newline = input.find('\n');
  const std::string_view path = input.substr(0, newline);
  const std::string_view body =
      newline == std::string_view::npos ? std::string_view() : input.substr(newline + 1);

  const google::protobuf::MethodDescriptor* method = nullptr;
  const grpc::Status resolved = sightline::requests::ResolveHttpMethod(path, method);
  if (!nlohmann::json::accept(sightline::requests::ErrorJson(resolved))) std::abort();
  if (resolved.ok() != (method != nullptr)) std::abort();
  if (method == nullptr) return 0;

  static const auto counted = sightline::requests::CountedFields(sightline::requests::Limits());
  std::vector<std::string> requests;
  const grpc::Status parsed = sightline::requests::JsonToRequests(*method, body, counted, requests);
  if (!nlohmann::json::accept(sightline::requests::ErrorJson(parsed))) std::abort();
  if (parsed.ok() && !method->client_streaming() && requests.size() != 1) std::abort();

  std::string json;
  if (sightline::requests::ResponseToJson(*method, body, json).ok() &&
      !nlohmann::json::accept(json))
    std::abort();
  return 0;
}
