#include "formats/predicted_poses_file.h"

#include <nlohmann/json.hpp>

#include "formats/json_node.h"
#include "formats/value_json.h"

namespace sightline::formats {

std::vector<v1::PredictedPose> ParsePredictedPosesJson(std::string_view text) {
  const nlohmann::json document = internal::ParseJsonText(text);
  const internal::JsonNode poses = internal::JsonNode::Root(document).Field("poses");
  std::vector<v1::PredictedPose> out;
  out.reserve(poses.ArraySize());
  for (std::size_t i = 0; i < poses.ArraySize(); ++i) {
    const internal::JsonNode node = poses.Element(i);
    // The object part reads like a snapshot's object.
    const v1::ObjectObservation object = internal::ParseObservation(node);
    v1::PredictedPose pose;
    pose.mutable_object()->set_type(object.type());
    pose.mutable_object()->set_id(object.id());
    *pose.mutable_pose() = object.pose();
    pose.set_weight(1.0);
    if (const auto weight = node.OptionalField("weight")) pose.set_weight(weight->Number());
    if (const auto category = node.OptionalField("category")) pose.set_category(category->String());
    out.push_back(std::move(pose));
  }
  return out;
}

std::string PredictedPosesJson(const google::protobuf::RepeatedPtrField<v1::PredictedPose>& poses) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (int i = 0; i < poses.size(); ++i) {
    const v1::PredictedPose& pose = poses[i];
    v1::ObjectObservation object;
    object.set_type(pose.object().type());
    object.set_id(pose.object().id());
    *object.mutable_pose() = pose.pose();
    nlohmann::ordered_json json =
        internal::ObservationToJson(object, "poses[" + std::to_string(i) + "]");
    json.erase("confidence");
    json["weight"] = pose.weight();
    json["category"] = pose.category();
    list.push_back(std::move(json));
  }
  nlohmann::ordered_json document = {{"quaternion_order", "wxyz"}, {"poses", std::move(list)}};
  return document.dump(1) + "\n";
}

}  // namespace sightline::formats
