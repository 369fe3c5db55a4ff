#include "formats/demonstration_file.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <utility>

#include "formats/json_node.h"
#include "formats/value_json.h"

namespace sightline::formats {
namespace {

using internal::JsonNode;

// Files converted from other tools state their quaternion order; accepting a
// different one silently would scramble every orientation.
void CheckQuaternionOrder(const JsonNode& node) {
  if (const auto order = node.OptionalField("quaternion_order")) {
    const std::string value = order->String();
    if (value != "wxyz") order->Fail("only \"wxyz\" is supported, got \"" + value + "\"");
  }
}

std::vector<v1::ObjectType> ParseObjectTypes(const JsonNode& node) {
  std::vector<v1::ObjectType> object_types;
  const auto list = node.OptionalField("object_types");
  if (!list) return object_types;
  for (std::size_t i = 0; i < list->ArraySize(); ++i) {
    const JsonNode entry = list->Element(i);
    v1::ObjectType object_type = internal::ParseObjectType(entry);
    const bool duplicate =
        std::any_of(object_types.begin(), object_types.end(),
                    [&](const auto& t) { return t.type() == object_type.type(); });
    if (duplicate) entry.Field("type").Fail("duplicate object type \"" + object_type.type() + "\"");
    object_types.push_back(std::move(object_type));
  }
  return object_types;
}

// Scene entries replace file-wide entries of the same type, in place, so the
// order stays that of the file.
std::vector<v1::ObjectType> MergeObjectTypes(std::vector<v1::ObjectType> file_wide,
                                             std::vector<v1::ObjectType> scene) {
  for (auto& object_type : scene) {
    const auto same = std::find_if(file_wide.begin(), file_wide.end(),
                                   [&](const auto& t) { return t.type() == object_type.type(); });
    if (same != file_wide.end()) {
      *same = std::move(object_type);
    } else {
      file_wide.push_back(std::move(object_type));
    }
  }
  return file_wide;
}

v1::Snapshot ParseSnapshot(const JsonNode& node) {
  v1::Snapshot snapshot;
  const JsonNode objects = node.Field("objects");
  for (std::size_t i = 0; i < objects.ArraySize(); ++i) {
    *snapshot.add_objects() = internal::ParseObservation(objects.Element(i));
  }
  return snapshot;
}

DemonstrationUpload ParseScene(const JsonNode& node, const std::string& file_source,
                               const std::vector<v1::ObjectType>& file_object_types) {
  CheckQuaternionOrder(node);
  DemonstrationUpload upload;
  upload.header.set_category(node.Field("category").String());
  const auto source = node.OptionalField("source");
  upload.header.set_source(source ? source->String() : file_source);
  if (const auto key = node.OptionalField("idempotency_key")) {
    upload.header.set_idempotency_key(key->String());
  }
  for (auto& object_type : MergeObjectTypes(file_object_types, ParseObjectTypes(node))) {
    *upload.header.add_object_types() = std::move(object_type);
  }
  const JsonNode snapshots = node.Field("snapshots");
  upload.snapshots.reserve(snapshots.ArraySize());
  for (std::size_t i = 0; i < snapshots.ArraySize(); ++i) {
    upload.snapshots.push_back(ParseSnapshot(snapshots.Element(i)));
  }
  return upload;
}

// dump() rejects strings that are not valid UTF-8; say where.
std::string Dump(const nlohmann::ordered_json& json, const std::string& path) {
  try {
    return json.dump();
  } catch (const nlohmann::json::type_error& e) {
    throw FormatError(path + ": " + e.what());
  }
}

}  // namespace

std::vector<DemonstrationUpload> ParseDemonstrationJson(std::string_view text) {
  const nlohmann::json document = internal::ParseJsonText(text);
  const JsonNode root = JsonNode::Root(document);
  if (!root.Has("scenes")) return {ParseScene(root, "", {})};
  if (root.Has("category")) {
    root.Fail(
        "has both \"scenes\" and \"category\"; use either the multi-scene or the "
        "single-scene form");
  }
  CheckQuaternionOrder(root);
  const auto source = root.OptionalField("source");
  const std::string file_source = source ? source->String() : "";
  const std::vector<v1::ObjectType> file_object_types = ParseObjectTypes(root);
  const JsonNode scenes = root.Field("scenes");
  std::vector<DemonstrationUpload> uploads;
  uploads.reserve(scenes.ArraySize());
  for (std::size_t i = 0; i < scenes.ArraySize(); ++i) {
    uploads.push_back(ParseScene(scenes.Element(i), file_source, file_object_types));
  }
  return uploads;
}

// One object per line: recordings run to thousands of objects, and a line per
// object keeps them readable and diffable without the bulk of full indenting.
std::string WriteDemonstrationJson(const std::vector<DemonstrationUpload>& scenes) {
  std::string out = R"({"quaternion_order":"wxyz","scenes":[)";
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const DemonstrationUpload& scene = scenes[s];
    const std::string scene_path = "scenes[" + std::to_string(s) + "]";
    nlohmann::ordered_json head = {{"category", scene.header.category()}};
    if (!scene.header.source().empty()) head["source"] = scene.header.source();
    if (!scene.header.idempotency_key().empty()) {
      head["idempotency_key"] = scene.header.idempotency_key();
    }
    if (scene.header.object_types_size() > 0) {
      nlohmann::ordered_json& types = head["object_types"] = nlohmann::ordered_json::array();
      for (int t = 0; t < scene.header.object_types_size(); ++t) {
        types.push_back(internal::ObjectTypeToJson(
            scene.header.object_types(t), scene_path + ".object_types[" + std::to_string(t) + "]"));
      }
    }
    std::string head_text = Dump(head, scene_path);
    head_text.pop_back();  // reopen the object: "snapshots" follows, written line by line
    out += (s == 0 ? "\n " : ",\n ") + head_text + R"(,"snapshots":[)";
    for (std::size_t n = 0; n < scene.snapshots.size(); ++n) {
      const v1::Snapshot& snapshot = scene.snapshots[n];
      const std::string snapshot_path = scene_path + ".snapshots[" + std::to_string(n) + "]";
      out += (n == 0 ? "\n  " : ",\n  ") + std::string(R"({"objects":[)");
      for (int o = 0; o < snapshot.objects_size(); ++o) {
        const std::string object_path = snapshot_path + ".objects[" + std::to_string(o) + "]";
        out += (o == 0 ? "\n   " : ",\n   ") +
               Dump(internal::ObservationToJson(snapshot.objects(o), object_path), object_path);
      }
      out += "]}";
    }
    out += "]}";
  }
  out += "]}\n";
  return out;
}

}  // namespace sightline::formats
