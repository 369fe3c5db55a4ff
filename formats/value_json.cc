#include "formats/value_json.h"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "formats/demonstration_file.h"

namespace sightline::formats::internal {
namespace {

// Ids are strings in the API, but hand-written files and some exporters use
// plain numbers; an integer is read as its decimal spelling.
std::string ParseId(const JsonNode& node) {
  const nlohmann::json& value = node.value();
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_unsigned()) return std::to_string(value.get<std::uint64_t>());
  if (value.is_number_integer()) return std::to_string(value.get<std::int64_t>());
  node.Fail("expected a string or an integer");
}

double Finite(double number, std::string_view path) {
  if (!std::isfinite(number)) {
    throw FormatError(std::string(path) + ": cannot write a non-finite number to JSON");
  }
  return number;
}

nlohmann::ordered_json FiniteArray(std::initializer_list<double> numbers, std::string_view path) {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (const double number : numbers) array.push_back(Finite(number, path));
  return array;
}

std::string SymmetryName(v1::Symmetry symmetry, std::string_view path) {
  switch (symmetry) {
    case v1::SYMMETRY_NONE:
      return "none";
    case v1::SYMMETRY_AXIAL:
      return "axial";
    case v1::SYMMETRY_SPHERICAL:
      return "spherical";
    default:
      throw FormatError(std::string(path) + ": symmetry " + std::to_string(symmetry) +
                        " has no JSON name");
  }
}

}  // namespace

v1::ObjectObservation ParseObservation(const JsonNode& node) {
  v1::ObjectObservation object;
  object.set_type(node.Field("type").String());
  object.set_id(ParseId(node.Field("id")));
  const auto position = node.Field("position").Numbers<3>();
  v1::Vector3& p = *object.mutable_pose()->mutable_position();
  p.set_x(position[0]);
  p.set_y(position[1]);
  p.set_z(position[2]);
  const auto orientation = node.Field("orientation").Numbers<4>();
  v1::Quaternion& q = *object.mutable_pose()->mutable_orientation();
  q.set_w(orientation[0]);
  q.set_x(orientation[1]);
  q.set_y(orientation[2]);
  q.set_z(orientation[3]);
  if (const auto confidence = node.OptionalField("confidence")) {
    object.set_confidence(confidence->Number());
  }
  return object;
}

nlohmann::ordered_json ObservationToJson(const v1::ObjectObservation& object,
                                         std::string_view path) {
  const v1::Vector3& p = object.pose().position();
  const v1::Quaternion& q = object.pose().orientation();
  const std::string prefix(path);
  nlohmann::ordered_json json = {
      {"type", object.type()},
      {"id", object.id()},
      {"position", FiniteArray({p.x(), p.y(), p.z()}, prefix + ".position")},
      {"orientation", FiniteArray({q.w(), q.x(), q.y(), q.z()}, prefix + ".orientation")},
  };
  // 0 means "not given"; omitting it keeps that meaning explicit on re-read.
  if (object.confidence() != 0.0) {
    json["confidence"] = Finite(object.confidence(), prefix + ".confidence");
  }
  return json;
}

v1::ObjectType ParseObjectType(const JsonNode& node) {
  v1::ObjectType object_type;
  object_type.set_type(node.Field("type").String());
  if (const auto symmetry = node.OptionalField("symmetry")) {
    const std::string name = symmetry->String();
    if (name == "none") {
      object_type.set_symmetry(v1::SYMMETRY_NONE);
    } else if (name == "axial") {
      object_type.set_symmetry(v1::SYMMETRY_AXIAL);
    } else if (name == "spherical") {
      object_type.set_symmetry(v1::SYMMETRY_SPHERICAL);
    } else {
      symmetry->Fail("expected \"none\", \"axial\" or \"spherical\", got \"" + name + "\"");
    }
  }
  if (const auto axis = node.OptionalField("axis")) {
    const auto xyz = axis->Numbers<3>();
    object_type.mutable_axis()->set_x(xyz[0]);
    object_type.mutable_axis()->set_y(xyz[1]);
    object_type.mutable_axis()->set_z(xyz[2]);
  }
  return object_type;
}

nlohmann::ordered_json ObjectTypeToJson(const v1::ObjectType& object_type, std::string_view path) {
  const std::string prefix(path);
  nlohmann::ordered_json json = {{"type", object_type.type()}};
  if (object_type.symmetry() != v1::SYMMETRY_UNSPECIFIED) {
    json["symmetry"] = SymmetryName(object_type.symmetry(), prefix + ".symmetry");
  }
  if (object_type.has_axis()) {
    const v1::Vector3& axis = object_type.axis();
    json["axis"] = FiniteArray({axis.x(), axis.y(), axis.z()}, prefix + ".axis");
  }
  return json;
}

}  // namespace sightline::formats::internal
