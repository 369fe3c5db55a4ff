#pragma once
// JSON encoding of the API value types shared by the demonstration file and
// the recognition query file: one observed object, one object type.

#include <nlohmann/json.hpp>
#include <string_view>

#include "formats/json_node.h"
#include "sightline/v1/types.pb.h"

namespace sightline::formats::internal {

// {"type", "id", "position": [x,y,z], "orientation": [w,x,y,z], "confidence"}.
v1::ObjectObservation ParseObservation(const JsonNode& node);
// `path` names the object in errors: JSON has no NaN or infinity, so writing
// a non-finite number throws FormatError instead of emitting null. Keys keep
// the documented order so written files read naturally.
nlohmann::ordered_json ObservationToJson(const v1::ObjectObservation& object,
                                         std::string_view path);

// {"type", "symmetry": "none"|"axial"|"spherical", "axis": [x,y,z]}.
v1::ObjectType ParseObjectType(const JsonNode& node);
nlohmann::ordered_json ObjectTypeToJson(const v1::ObjectType& object_type, std::string_view path);

}  // namespace sightline::formats::internal
