#include "storage/model_rules.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <cmath>
#include <string>
#include <vector>

namespace sightline::storage {
namespace {

namespace pb = google::protobuf;

Status Invalid(const std::string& field, const std::string& problem) {
  return Status(Code::kInvalidArgument, field + ": " + problem);
}

// Every double and float field of `message` and its sub-messages, by
// reflection, so a field added to the model later is checked too.
Status CheckFinite(const pb::Message& message, const std::string& path,
                   const pb::FieldDescriptor* skip = nullptr) {
  const pb::Reflection& reflection = *message.GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  reflection.ListFields(message, &fields);
  for (const pb::FieldDescriptor* field : fields) {
    if (field == skip) continue;
    const std::string name = path + "." + field->name();
    const int count = field->is_repeated() ? reflection.FieldSize(message, field) : 1;
    for (int i = 0; i < count; ++i) {
      const bool repeated = field->is_repeated();
      switch (field->cpp_type()) {
        case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
          const double v = repeated ? reflection.GetRepeatedDouble(message, field, i)
                                    : reflection.GetDouble(message, field);
          if (!std::isfinite(v)) return Invalid(name, "must be finite");
          break;
        }
        case pb::FieldDescriptor::CPPTYPE_FLOAT: {
          const float v = repeated ? reflection.GetRepeatedFloat(message, field, i)
                                   : reflection.GetFloat(message, field);
          if (!std::isfinite(v)) return Invalid(name, "must be finite");
          break;
        }
        case pb::FieldDescriptor::CPPTYPE_MESSAGE: {
          const pb::Message& sub = repeated ? reflection.GetRepeatedMessage(message, field, i)
                                            : reflection.GetMessage(message, field);
          if (Status s = CheckFinite(sub, repeated ? name + "[" + std::to_string(i) + "]" : name);
              !s.ok()) {
            return s;
          }
          break;
        }
        default:
          break;
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status CheckModelContent(const v1::SceneModel& model) {
  if (model.isms_size() == 0) return Invalid("model.isms", "must not be empty");
  // Indices must stay inside the model, or recognition would read out of bounds.
  const int objects = model.objects_size();
  for (int i = 0; i < model.isms_size(); ++i) {
    const v1::Ism& ism = model.isms(i);
    const std::string path = "model.isms[" + std::to_string(i) + "]";
    if (ism.reference_object() < 0 || ism.reference_object() >= objects) {
      return Invalid(path + ".reference_object", "out of range");
    }
    if (ism.anchor_object() < -1 || ism.anchor_object() >= objects) {
      return Invalid(path + ".anchor_object", "out of range");
    }
    if (ism.parent() >= i || (i > 0 && ism.parent() < 0) || (i == 0 && ism.parent() != -1)) {
      return Invalid(path + ".parent", "must name an earlier ISM (-1 for the root)");
    }
    for (int m = 0; m < ism.members_size(); ++m) {
      const v1::IsmMember& member = ism.members(m);
      const std::string member_path = path + ".members[" + std::to_string(m) + "]";
      const bool sub = member.node_case() == v1::IsmMember::kSubIsm;
      if (sub && (member.sub_ism() <= i || member.sub_ism() >= model.isms_size())) {
        return Invalid(member_path + ".sub_ism", "must name a later ISM");
      }
      if (!sub && (member.object() < 0 || member.object() >= objects)) {
        return Invalid(member_path + ".object", "out of range");
      }
      if (member.relations_size() % 7 != 0) {
        return Invalid(member_path + ".relations", "must hold 7 numbers per pose");
      }
    }
  }
  return CheckFinite(
      model, "model",
      v1::SceneModel::descriptor()->FindFieldByNumber(v1::SceneModel::kSummaryFieldNumber));
}

}  // namespace sightline::storage
