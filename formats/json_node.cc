#include "formats/json_node.h"

#include <utility>

#include "formats/demonstration_file.h"

namespace sightline::formats::internal {
namespace {

// "a string", "an array of 3 elements", ...: what was found instead.
std::string Describe(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float:
      return "a number";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array of " + std::to_string(value.size()) +
             (value.size() == 1 ? " element" : " elements");
    case nlohmann::json::value_t::binary:
    case nlohmann::json::value_t::discarded:
      break;
  }
  return "an unsupported value";
}

}  // namespace

nlohmann::json ParseJsonText(std::string_view text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, or out_of_range for a number beyond double's range. what()
    // starts with "[json.exception.parse_error.101] "; the id is noise to a
    // user, the position and reason after it are not.
    std::string_view reason = e.what();
    if (const auto end_of_id = reason.find("] "); end_of_id != std::string_view::npos) {
      reason.remove_prefix(end_of_id + 2);
    }
    throw FormatError("$: invalid JSON: " + std::string(reason));
  }
}

bool JsonNode::Has(std::string_view key) const {
  ExpectObject();
  return value_->contains(key);
}

JsonNode JsonNode::Field(std::string_view key) const {
  std::optional<JsonNode> field = OptionalField(key);
  if (!field) {
    const std::string child_path =
        path_.empty() ? std::string(key) : path_ + "." + std::string(key);
    throw FormatError(child_path + ": missing required field");
  }
  return *std::move(field);
}

std::optional<JsonNode> JsonNode::OptionalField(std::string_view key) const {
  ExpectObject();
  const auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonNode(*it, path_.empty() ? std::string(key) : path_ + "." + std::string(key));
}

std::size_t JsonNode::ArraySize() const {
  if (!value_->is_array()) Fail("expected an array, got " + Describe(*value_));
  return value_->size();
}

JsonNode JsonNode::Element(std::size_t index) const {
  return JsonNode((*value_)[index], path_ + "[" + std::to_string(index) + "]");
}

std::string JsonNode::String() const {
  if (!value_->is_string()) Fail("expected a string, got " + Describe(*value_));
  return value_->get<std::string>();
}

double JsonNode::Number() const {
  if (!value_->is_number()) Fail("expected a number, got " + Describe(*value_));
  return value_->get<double>();
}

bool JsonNode::Bool() const {
  if (!value_->is_boolean()) Fail("expected a boolean, got " + Describe(*value_));
  return value_->get<bool>();
}

void JsonNode::Fail(std::string_view message) const {
  throw FormatError(path() + ": " + std::string(message));
}

void JsonNode::ExpectObject() const {
  if (!value_->is_object()) Fail("expected an object, got " + Describe(*value_));
}

void JsonNode::ExpectNumberArray(std::size_t size) const {
  const std::string expected = "expected an array of " + std::to_string(size) + " numbers";
  if (!value_->is_array() || value_->size() != size) {
    Fail(expected + ", got " + Describe(*value_));
  }
  for (std::size_t i = 0; i < size; ++i) {
    if (!(*value_)[i].is_number()) {
      Fail(expected + ", got " + Describe((*value_)[i]) + " at [" + std::to_string(i) + "]");
    }
  }
}

}  // namespace sightline::formats::internal
