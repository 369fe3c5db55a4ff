#pragma once
// Writes an answer in protobuf's JSON mapping by reflection, byte for byte as
// MessageToJsonString with always_print_primitive_fields writes it, four
// times faster: protobuf's printer serializes the message again and walks
// it through a type resolver and a tree of default values.
//
// It writes only what it knows protobuf writes the same way: messages,
// repeated fields, maps of at most one entry (protobuf writes more in the
// order of its hash map), strings of printable ASCII, bools, known enum
// values, integers, doubles, bytes and timestamps. For anything else (other
// well-known types, floats, other characters...) it answers false,
// and the caller prints with MessageToJsonString.

#include <google/protobuf/message.h>

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace sightline::requests {

// `message` as JSON in `json`, every field written (defaults too), fields
// by their JSON names; false, with `json` unspecified, if the message holds
// something left to protobuf's printer.
bool WriteJson(const google::protobuf::Message& message, std::string& json);

// Takes the next piece of the JSON; false to stop writing.
using PieceWriter = std::function<bool(std::string_view)>;

// As WriteJson, the JSON handed to `write` in pieces of about `piece` bytes
// while it is written, so that a large message's JSON is never held whole.
// False if `write` refused a piece, or if the message holds something left
// to protobuf's printer: that may be found after pieces went out, so a
// caller that cannot take them back writes once to a `write` that drops
// them, first.
bool WriteJsonInPieces(const google::protobuf::Message& message, size_t piece,
                       const PieceWriter& write);

}  // namespace sightline::requests
