#pragma once
// Path-aware read access to a parsed JSON document. Every accessor that finds
// the wrong structure throws FormatError naming the JSON path, e.g.
// "scenes[0].snapshots[3].objects[1].orientation: expected an array of 4
// numbers", so a user can find the mistake in a large recording.

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace sightline::formats::internal {

// Parses JSON text; syntax errors (including truncated input, numbers beyond
// double's range such as 1e400, and the NaN or Infinity literals JSON does not
// have) become FormatError with path "$".
nlohmann::json ParseJsonText(std::string_view text);

// A value inside a document together with its path from the root. The root's
// path is "$"; children are "key", "key.sub", "key[3]". The referenced JSON
// value must outlive the node.
class JsonNode {
 public:
  static JsonNode Root(const nlohmann::json& document) { return JsonNode(document, ""); }

  const nlohmann::json& value() const { return *value_; }
  std::string path() const { return path_.empty() ? "$" : path_; }

  // Object access; all of these require this node to be a JSON object.
  bool Has(std::string_view key) const;
  JsonNode Field(std::string_view key) const;  // throws if missing
  std::optional<JsonNode> OptionalField(std::string_view key) const;

  // Array access; ArraySize requires this node to be an array.
  std::size_t ArraySize() const;
  JsonNode Element(std::size_t index) const;  // index < ArraySize()

  std::string String() const;
  double Number() const;
  bool Bool() const;
  template <std::size_t N>
  std::array<double, N> Numbers() const {
    std::array<double, N> numbers{};
    ExpectNumberArray(N);
    for (std::size_t i = 0; i < N; ++i) numbers[i] = (*value_)[i].get<double>();
    return numbers;
  }

  [[noreturn]] void Fail(std::string_view message) const;

 private:
  JsonNode(const nlohmann::json& value, std::string path)
      : value_(&value), path_(std::move(path)) {}
  void ExpectObject() const;
  void ExpectNumberArray(std::size_t size) const;

  const nlohmann::json* value_;
  std::string path_;
};

}  // namespace sightline::formats::internal
