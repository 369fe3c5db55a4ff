// The object database (asr_object_database exported to JSON): we read each
// entry's type, rotational symmetry and recognizable directions (normals).
#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "formats/demonstration_file.h"
#include "formats/json_node.h"

namespace sightline::formats {
namespace {

// The normals of one database entry: "normals" maps normal files to lists
// of object-frame unit vectors. The file named after the type ("Cup.nv.txt")
// is the one the original's next-best-view loads; other files are variants
// for particular setups ("Cup_gedeck_schrank_2.nv.txt"), used only if the
// type's own file is missing (then the first in name order).
std::vector<std::array<double, 3>> EntryNormals(const internal::JsonNode& entry,
                                                const std::string& type) {
  std::vector<std::array<double, 3>> normals;
  const auto files = entry.OptionalField("normals");
  if (!files) return normals;
  if (!files->value().is_object()) files->Fail("expected an object keyed by normals file");
  if (files->value().empty()) return normals;
  std::string chosen = type + ".nv.txt";
  if (!files->Has(chosen)) chosen = files->value().begin().key();
  const internal::JsonNode list = files->Field(chosen);
  for (std::size_t i = 0; i < list.ArraySize(); ++i) {
    normals.push_back(list.Element(i).Numbers<3>());
  }
  return normals;
}

}  // namespace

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
  // Normals of a type come from its first entry (in key order) that has any.
  std::map<std::string, std::vector<std::array<double, 3>>> normals_by_type;
  for (const auto& [key, entry] : objects.value().items()) {
    const internal::JsonNode node = objects.Field(key);
    const bool axial = node.Field("rotation_invariant").Bool();
    const std::string type = node.Field("type").String();
    axial_by_type[type] |= axial;
    std::vector<std::array<double, 3>> normals = EntryNormals(node, type);
    auto& known = normals_by_type[type];
    if (known.empty()) known = std::move(normals);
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
    for (const auto& n : normals_by_type[type]) {
      v1::Vector3& normal = *object_type.add_normals();
      normal.set_x(n[0]);
      normal.set_y(n[1]);
      normal.set_z(n[2]);
    }
  }
  return object_types;
}

}  // namespace sightline::formats
