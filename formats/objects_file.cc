// The recognition query file: {"objects": [...]}, objects as in a snapshot.
#include <nlohmann/json.hpp>

#include "formats/demonstration_file.h"
#include "formats/json_node.h"
#include "formats/value_json.h"

namespace sightline::formats {

std::vector<v1::ObjectObservation> ParseObjectsJson(std::string_view text) {
  const nlohmann::json document = internal::ParseJsonText(text);
  const internal::JsonNode objects = internal::JsonNode::Root(document).Field("objects");
  std::vector<v1::ObjectObservation> observations;
  observations.reserve(objects.ArraySize());
  for (std::size_t i = 0; i < objects.ArraySize(); ++i) {
    observations.push_back(internal::ParseObservation(objects.Element(i)));
  }
  return observations;
}

}  // namespace sightline::formats
