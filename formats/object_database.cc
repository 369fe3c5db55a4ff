// The object database (asr_object_database exported to JSON): we read only
// each entry's type and rotational symmetry.
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "formats/demonstration_file.h"
#include "formats/json_node.h"

namespace sightline::formats {

std::vector<v1::ObjectType> ParseObjectDatabaseJson(std::string_view text) {
  const nlohmann::json document = internal::ParseJsonText(text);
  const internal::JsonNode objects = internal::JsonNode::Root(document).Field("objects");
  if (!objects.value().is_object()) objects.Fail("expected an object keyed by recognizer/type");

  // A type can be listed under several recognizers (e.g. "descriptor/Smacks"
  // and "textured/Smacks"). Should they disagree, axial wins: treating a
  // symmetric object as asymmetric makes its unobservable spin look like real
  // variation between demonstrations and spoils learning, while wrongly
  // treating an asymmetric one as axial only discards one rotational degree of
  // freedom. The map keeps the output sorted by type, hence deterministic.
  std::map<std::string, bool> axial_by_type;
  for (const auto& [key, entry] : objects.value().items()) {
    const internal::JsonNode node = objects.Field(key);
    const bool axial = node.Field("rotation_invariant").Bool();
    axial_by_type[node.Field("type").String()] |= axial;
  }

  std::vector<v1::ObjectType> object_types;
  object_types.reserve(axial_by_type.size());
  for (const auto& [type, axial] : axial_by_type) {
    v1::ObjectType& object_type = object_types.emplace_back();
    object_type.set_type(type);
    object_type.set_symmetry(axial ? v1::SYMMETRY_AXIAL : v1::SYMMETRY_NONE);
    if (axial) {
      object_type.mutable_axis()->set_y(1.0);  // the original robot's convention: local Y
    }
  }
  return object_types;
}

}  // namespace sightline::formats
