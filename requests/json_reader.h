#pragma once
// Reads a request body in protobuf's JSON mapping straight into a message,
// by reflection, in one pass of nlohmann's SAX parser: twice as fast as
// protobuf's own parser (JsonStringToMessage), which goes through a type
// resolver and a stream writer, and nlohmann's lexer is most of what is left.
//
// It reads only what it knows protobuf reads the same way: messages,
// repeated fields, string-keyed maps, strings, bools, enums (by name or
// known number), integers (as numbers, or decimal strings), doubles (as
// numbers, or "NaN", "Infinity", "-Infinity"), null for a field outside a
// oneof, JSON or original field names. Anything else (well-known types,
// floats, bytes, a duplicate key, a second member of a oneof, an unknown
// field, a quoted number in another spelling, malformed JSON...) it leaves
// to protobuf: the caller parses that body with JsonStringToMessage, which
// accepts or refuses it in its own words. So the two never disagree on a
// body, only on the time they take.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <span>
#include <string_view>

namespace sightline::requests {

// At most `max` elements in `field`, a repeated field of the message read.
struct ElementLimit {
  const google::protobuf::FieldDescriptor* field;
  long long max;
};

enum class JsonRead {
  kRead,        // `message` holds the body
  kNotHandled,  // `message` is partly filled: parse the body with protobuf instead
  kOverLimit,   // a field holds more elements than its limit: `over_limit` names it
};

// Reads `json` into `message` (which must be empty). A field of `limits` is
// refused as soon as its array holds one element too many, before the rest
// of the body is read: the message then holds no more than `max` of them.
JsonRead ReadJson(std::string_view json, std::span<const ElementLimit> limits,
                  google::protobuf::Message& message,
                  const google::protobuf::FieldDescriptor*& over_limit);

}  // namespace sightline::requests
