#include "requests/http_transcoder.h"

#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/util/json_util.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "requests/json_reader.h"
#include "requests/json_writer.h"
#include "requests/status_code_name.h"

namespace sightline::requests {

namespace {

namespace pb = google::protobuf;

constexpr std::string_view kPrefix = "/v1/";
constexpr char kPackage[] = "sightline.v1.";

std::unique_ptr<pb::Message> NewMessage(const pb::Descriptor& type) {
  const pb::Message* prototype = pb::MessageFactory::generated_factory()->GetPrototype(&type);
  return std::unique_ptr<pb::Message>(prototype->New());
}

// Finds an array directly inside an array. No field of the API takes a list
// of lists, and protobuf's JSON parser reads `"objects": [[]]` as no
// objects at all instead of refusing it. A SAX pass: no document is built.
class NestedArrayFinder : public nlohmann::json_sax<nlohmann::json> {
 public:
  // The JSON path of the first inner array ("objects[0]"), if there is one.
  std::optional<std::string> found;

  bool start_array(std::size_t) override {
    if (!open_.empty() && open_.back().is_array) {
      found = Path() + "[" + std::to_string(open_.back().items) + "]";
      return false;
    }
    Item();
    open_.push_back({true, pending_key_, 0});
    return true;
  }
  bool start_object(std::size_t) override {
    Item();
    open_.push_back({false, pending_key_, 0});
    return true;
  }
  bool end_array() override { return Close(); }
  bool end_object() override { return Close(); }
  bool key(string_t& name) override {
    pending_key_ = name;
    return true;
  }
  bool null() override { return Item(); }
  bool boolean(bool) override { return Item(); }
  bool number_integer(number_integer_t) override { return Item(); }
  bool number_unsigned(number_unsigned_t) override { return Item(); }
  bool number_float(number_float_t, const string_t&) override { return Item(); }
  bool string(string_t&) override { return Item(); }
  bool binary(binary_t&) override { return Item(); }
  // Malformed JSON is protobuf's to report, in its own words.
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  struct Open {
    bool is_array;
    std::string name;  // the key it is the value of ("" inside an array)
    int items;         // values so far, for an array
  };
  bool Item() {
    if (!open_.empty() && open_.back().is_array) {
      ++open_.back().items;
      pending_key_.clear();
    }
    return true;
  }
  bool Close() {
    if (!open_.empty()) open_.pop_back();
    return true;
  }
  std::string Path() const {
    std::string path;
    for (std::size_t i = 1; i < open_.size(); ++i) {
      if (open_[i - 1].is_array) {
        path += "[" + std::to_string(open_[i - 1].items - 1) + "]";
      } else {
        path += (path.empty() ? "" : ".") + open_[i].name;
      }
    }
    return path;
  }
  std::vector<Open> open_;
  std::string pending_key_;
};

// protobuf's own JSON parser, for what ReadJson leaves to it.
grpc::Status ParseWithProtobuf(const pb::Descriptor& type, std::string_view json,
                               const std::string& field, std::string& serialized) {
  NestedArrayFinder nested;
  nlohmann::json::sax_parse(json, &nested, nlohmann::json::input_format_t::json, false);
  if (nested.found.has_value()) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            field + (nested.found->starts_with("[") ? "" : ".") + *nested.found +
                ": a list inside a list; no field takes one"};
  }
  std::unique_ptr<pb::Message> message = NewMessage(type);
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto parsed = pb::util::JsonStringToMessage(pb::StringPiece(json.data(), json.size()),
                                                    message.get(), options);
  if (!parsed.ok()) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            field + ": not a " + type.name() + " in JSON: " + std::string(parsed.message())};
  }
  if (!message->SerializeToString(&serialized)) {
    return {grpc::StatusCode::INVALID_ARGUMENT, field + ": cannot be encoded"};
  }
  return grpc::Status::OK;
}

grpc::Status ParseOne(const pb::Descriptor& type, std::string_view json,
                      std::span<const CountedField> counted, const std::string& field,
                      std::string& serialized) {
  if (json.empty()) json = "{}";
  std::vector<ElementLimit> limits;
  for (const CountedField& c : counted)
    if (c.field->containing_type() == &type) limits.push_back({c.field, c.limit.value});
  std::unique_ptr<pb::Message> message = NewMessage(type);
  const pb::FieldDescriptor* over_limit = nullptr;
  switch (ReadJson(json, limits, *message, over_limit)) {
    case JsonRead::kRead:
      if (!message->SerializeToString(&serialized)) {
        return {grpc::StatusCode::INVALID_ARGUMENT, field + ": cannot be encoded"};
      }
      return grpc::Status::OK;
    case JsonRead::kOverLimit:
      for (const CountedField& c : counted) {
        if (c.field == over_limit)
          return OverLimitUncounted(c.field->name(), c.limit, std::string(c.what));
      }
      break;
    case JsonRead::kNotHandled:
      break;
  }
  return ParseWithProtobuf(type, json, field, serialized);
}

}  // namespace

grpc::Status ResolveHttpMethod(std::string_view path, const pb::MethodDescriptor*& method) {
  method = nullptr;
  auto not_found = [&] {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "path: no method at '" +
                                                         std::string(path.substr(0, 200)) +
                                                         "' (expected /v1/<Service>/<Method>, e.g. "
                                                         "/v1/RecognitionService/Recognize)");
  };
  if (path.substr(0, kPrefix.size()) != kPrefix) return not_found();
  const std::string_view rest = path.substr(kPrefix.size());
  const size_t slash = rest.find('/');
  if (slash == std::string_view::npos) return not_found();
  const std::string_view service_name = rest.substr(0, slash);
  const std::string_view method_name = rest.substr(slash + 1);
  if (service_name.empty() || method_name.empty() ||
      service_name.find('.') != std::string_view::npos) {
    return not_found();
  }
  const pb::ServiceDescriptor* service =
      pb::DescriptorPool::generated_pool()->FindServiceByName(kPackage + std::string(service_name));
  if (service == nullptr) return not_found();
  method = service->FindMethodByName(std::string(method_name));
  if (method == nullptr) return not_found();
  return grpc::Status::OK;
}

std::string GrpcMethodName(const pb::MethodDescriptor& method) {
  return "/" + method.service()->full_name() + "/" + method.name();
}

grpc::Status JsonToRequests(const pb::MethodDescriptor& method, std::string_view body,
                            std::span<const CountedField> counted,
                            std::vector<std::string>& requests) {
  requests.clear();
  if (!method.client_streaming()) {
    requests.emplace_back();
    return ParseOne(*method.input_type(), body, counted, "body", requests.back());
  }
  // A stream of requests: split the array with a JSON parser, then read
  // each element as one request.
  const nlohmann::json array = nlohmann::json::parse(body, nullptr, false);
  if (array.is_discarded() || !array.is_array()) {
    return {grpc::StatusCode::INVALID_ARGUMENT, "body: " + method.name() +
                                                    " takes a JSON array of " +
                                                    method.input_type()->name() + " messages"};
  }
  requests.reserve(array.size());
  for (size_t i = 0; i < array.size(); ++i) {
    if (!array[i].is_object()) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "body[" + std::to_string(i) + "]: not a JSON object"};
    }
    requests.emplace_back();
    if (auto s = ParseOne(*method.input_type(), array[i].dump(), counted,
                          "body[" + std::to_string(i) + "]", requests.back());
        !s.ok()) {
      return s;
    }
  }
  return grpc::Status::OK;
}

grpc::Status ParseResponse(const pb::MethodDescriptor& method, std::string_view response,
                           std::unique_ptr<pb::Message>& message) {
  message = NewMessage(*method.output_type());
  if (!message->ParseFromArray(response.data(), static_cast<int>(response.size()))) {
    return {grpc::StatusCode::INTERNAL, "the server's answer could not be decoded"};
  }
  return grpc::Status::OK;
}

grpc::Status ResponseToJson(const pb::MethodDescriptor& method, std::string_view response,
                            std::string& json) {
  std::unique_ptr<pb::Message> message;
  if (auto s = ParseResponse(method, response, message); !s.ok()) return s;
  return MessageToJson(*message, json);
}

grpc::Status MessageToJson(const pb::Message& message, std::string& json) {
  if (WriteJson(message, json)) return grpc::Status::OK;
  pb::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  json.clear();
  const auto printed = pb::util::MessageToJsonString(message, &json, options);
  if (!printed.ok()) {
    return {grpc::StatusCode::INTERNAL,
            "the server's answer could not be written as JSON: " + std::string(printed.message())};
  }
  return grpc::Status::OK;
}

int HttpStatusFor(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return 200;
    case grpc::StatusCode::CANCELLED:
      return 499;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::OUT_OF_RANGE:
      return 400;
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return 504;
    case grpc::StatusCode::NOT_FOUND:
      return 404;
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::ABORTED:
      return 409;
    case grpc::StatusCode::PERMISSION_DENIED:
      return 403;
    case grpc::StatusCode::UNAUTHENTICATED:
      return 401;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return 429;
    case grpc::StatusCode::UNIMPLEMENTED:
      return 501;
    case grpc::StatusCode::UNAVAILABLE:
      return 503;
    default:
      return 500;
  }
}

std::string ErrorJson(const grpc::Status& status) {
  return nlohmann::ordered_json{{"code", static_cast<int>(status.error_code())},
                                {"status", StatusCodeName(status.error_code())},
                                {"message", status.error_message()}}
      .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

}  // namespace sightline::requests
