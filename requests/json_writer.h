#pragma once
// Writes an answer in protobuf's JSON mapping by reflection, byte for byte as
// MessageToJsonString with always_print_primitive_fields writes it, four
// times faster: protobuf's printer serializes the message again and walks
// it through a type resolver and a tree of default values.
//
// It writes only what it knows protobuf writes the same way: messages,
// repeated fields, maps of at most one entry (protobuf writes more in the
// order of its hash map), strings of printable ASCII, bools, known enum
// values, integers and doubles. For anything else (well-known types,
// floats, bytes, other characters...) it answers false, and the caller
// prints with MessageToJsonString.

#include <google/protobuf/message.h>

#include <string>

namespace sightline::requests {

// `message` as JSON in `json`, every field written (defaults too), fields
// by their JSON names; false, with `json` unspecified, if the message holds
// something left to protobuf's printer.
bool WriteJson(const google::protobuf::Message& message, std::string& json);

}  // namespace sightline::requests
