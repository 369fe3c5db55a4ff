#include "convert/proto_conversion.h"

#include "convert/request_conversion.h"

namespace sightline::convert {

Eigen::Vector3d ToCore(const v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

void ToProto(const Eigen::Vector3d& v, v1::Vector3& out) {
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
}

namespace {

constexpr int kPoseDoubles = 7;

core::Symmetry ToCore(v1::Symmetry symmetry) {
  switch (symmetry) {
    case v1::SYMMETRY_AXIAL:
      return core::Symmetry::kAxial;
    case v1::SYMMETRY_SPHERICAL:
      return core::Symmetry::kSpherical;
    default:
      return core::Symmetry::kNone;
  }
}

v1::Symmetry ToProto(core::Symmetry symmetry) {
  switch (symmetry) {
    case core::Symmetry::kAxial:
      return v1::SYMMETRY_AXIAL;
    case core::Symmetry::kSpherical:
      return v1::SYMMETRY_SPHERICAL;
    case core::Symmetry::kNone:
      break;
  }
  return v1::SYMMETRY_NONE;
}

core::ObjectSymmetry SymmetryOf(v1::Symmetry symmetry, const v1::Vector3* axis) {
  core::ObjectSymmetry out;
  out.symmetry = ToCore(symmetry);
  if (axis != nullptr) {
    const Eigen::Vector3d a = convert::ToCore(*axis);
    if (a.norm() > 0.0) out.axis = a.normalized();
  }
  return out;
}

void AppendPose(const Eigen::Isometry3d& pose, google::protobuf::RepeatedField<double>& out) {
  const Eigen::Quaterniond q(pose.linear());
  for (double value : {pose.translation().x(), pose.translation().y(), pose.translation().z(),
                       q.w(), q.x(), q.y(), q.z()}) {
    out.Add(value);
  }
}

v1::ObjectRef RefOf(const core::SceneObject& object) {
  v1::ObjectRef ref;
  ref.set_type(object.type);
  ref.set_id(object.id);
  return ref;
}

}  // namespace

Eigen::Isometry3d ToCore(const v1::Pose& pose) {
  const auto& q = pose.orientation();
  return core::MakePose(ToCore(pose.position()), Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()));
}

v1::Pose ToProto(const Eigen::Isometry3d& pose) {
  v1::Pose out;
  ToProto(Eigen::Vector3d(pose.translation()), *out.mutable_position());
  const Eigen::Quaterniond q(pose.linear());
  out.mutable_orientation()->set_w(q.w());
  out.mutable_orientation()->set_x(q.x());
  out.mutable_orientation()->set_y(q.y());
  out.mutable_orientation()->set_z(q.z());
  return out;
}

core::ObjectObservation ToCore(const v1::ObjectObservation& object) {
  return {object.type(), object.id(), ToCore(object.pose()),
          object.confidence() > 0.0 ? object.confidence() : 1.0};
}

v1::ObjectObservation ToProto(const core::ObjectObservation& object) {
  v1::ObjectObservation out;
  out.set_type(object.type);
  out.set_id(object.id);
  *out.mutable_pose() = ToProto(object.pose);
  out.set_confidence(object.confidence);
  return out;
}

std::vector<core::ObjectObservation> ToCore(
    const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects) {
  std::vector<core::ObjectObservation> out;
  out.reserve(objects.size());
  for (const auto& object : objects) out.push_back(ToCore(object));
  return out;
}

core::Snapshot ToCore(const v1::Snapshot& snapshot) { return {ToCore(snapshot.objects())}; }

core::ObjectSymmetry ToCore(const v1::ObjectType& type) {
  return SymmetryOf(type.symmetry(), type.has_axis() ? &type.axis() : nullptr);
}

void MergeSymmetries(const google::protobuf::RepeatedPtrField<v1::ObjectType>& types,
                     core::SymmetryTable& table) {
  for (const auto& type : types) {
    if (type.symmetry() != v1::SYMMETRY_UNSPECIFIED) table[type.type()] = ToCore(type);
  }
}

core::RecognitionParameters ToCore(const v1::RecognitionParameters& parameters) {
  // A model stored with fixed tolerances (every model learned before derived
  // ones) keeps them.
  return WithOverrides(core::RecognitionParameters{}, parameters);
}

v1::RecognitionParameters ToProto(const core::RecognitionParameters& parameters) {
  v1::RecognitionParameters out;
  out.set_bin_size(parameters.bin_size);
  out.set_max_angle_deg(parameters.max_angle_deg);
  out.mutable_detector_noise()->set_position_m(parameters.detector_noise.position_m);
  out.mutable_detector_noise()->set_angle_deg(parameters.detector_noise.angle_deg);
  return out;
}

core::SceneModel ToCore(const v1::SceneModel& model) {
  core::SceneModel out;
  out.category = model.name();
  for (const auto& object : model.objects()) {
    out.objects.push_back(
        {object.type(), object.id(),
         SymmetryOf(object.symmetry(), object.has_axis() ? &object.axis() : nullptr)});
  }
  auto index_of = [&](const v1::ObjectRef& ref) {
    for (size_t i = 0; i < out.objects.size(); ++i) {
      if (out.objects[i].type == ref.type() && out.objects[i].id == ref.id())
        return static_cast<int>(i);
    }
    return -1;
  };
  std::vector<core::Relation> relations;
  for (const auto& relation : model.topology()) {
    relations.push_back({index_of(relation.a()), index_of(relation.b())});
  }
  out.topology = core::RelationTopology(static_cast<int>(out.objects.size()), std::move(relations));
  for (const auto& ism : model.isms()) {
    core::Ism core_ism;
    core_ism.name = ism.name();
    core_ism.reference_object = ism.reference_object();
    core_ism.anchor_object = ism.anchor_object();
    core_ism.parent = ism.parent();
    core_ism.leaf_count = ism.leaf_count();
    for (const auto& member : ism.members()) {
      core::IsmMember core_member;
      if (member.node_case() == v1::IsmMember::kSubIsm) {
        core_member.sub_ism = member.sub_ism();
        core_member.object = model.isms(member.sub_ism()).reference_object();
      } else {
        core_member.object = member.object();
      }
      const auto& values = member.relations();
      for (int k = 0; k + kPoseDoubles <= values.size(); k += kPoseDoubles) {
        core_member.relations.push_back(core::MakePose(
            {values[k], values[k + 1], values[k + 2]},
            Eigen::Quaterniond(values[k + 3], values[k + 4], values[k + 5], values[k + 6])));
      }
      core_ism.members.push_back(std::move(core_member));
    }
    out.isms.push_back(std::move(core_ism));
  }
  out.parameters = ToCore(model.parameters());
  return out;
}

void ToProto(const core::SceneModel& model, v1::SceneModel& out) {
  out.set_name(model.category);
  out.clear_objects();
  for (const auto& object : model.objects) {
    auto* o = out.add_objects();
    o->set_type(object.type);
    o->set_id(object.id);
    o->set_symmetry(ToProto(object.symmetry.symmetry));
    if (object.symmetry.symmetry == core::Symmetry::kAxial)
      ToProto(object.symmetry.axis, *o->mutable_axis());
  }
  out.clear_topology();
  for (const auto& relation : model.topology.relations()) {
    auto* r = out.add_topology();
    *r->mutable_a() = RefOf(model.objects[relation.a]);
    *r->mutable_b() = RefOf(model.objects[relation.b]);
  }
  out.clear_isms();
  for (const auto& ism : model.isms) {
    auto* i = out.add_isms();
    i->set_name(ism.name);
    i->set_reference_object(ism.reference_object);
    i->set_anchor_object(ism.anchor_object);
    i->set_parent(ism.parent);
    i->set_leaf_count(ism.leaf_count);
    for (const auto& member : ism.members) {
      auto* m = i->add_members();
      if (member.is_sub_scene()) {
        m->set_sub_ism(member.sub_ism);
      } else {
        m->set_object(member.object);
      }
      for (const auto& relation : member.relations) AppendPose(relation, *m->mutable_relations());
      m->set_relation_count(static_cast<int>(member.relations.size()));
    }
  }
  *out.mutable_parameters() = ToProto(model.parameters);
}

v1::TopologyStrategy ToProto(core::TopologyStrategy strategy) {
  switch (strategy) {
    case core::TopologyStrategy::kStar:
      return v1::TOPOLOGY_STRATEGY_STAR;
    case core::TopologyStrategy::kComplete:
      return v1::TOPOLOGY_STRATEGY_COMPLETE;
    case core::TopologyStrategy::kExplicit:
      return v1::TOPOLOGY_STRATEGY_EXPLICIT;
    case core::TopologyStrategy::kHeuristic:
      return v1::TOPOLOGY_STRATEGY_HEURISTIC;
    case core::TopologyStrategy::kOptimized:
      return v1::TOPOLOGY_STRATEGY_OPTIMIZED;
  }
  return v1::TOPOLOGY_STRATEGY_UNSPECIFIED;
}

v1::Optimizer ToProto(core::OptimizerKind kind) {
  switch (kind) {
    case core::OptimizerKind::kHillClimbing:
      return v1::OPTIMIZER_HILL_CLIMBING;
    case core::OptimizerKind::kSimulatedAnnealing:
      return v1::OPTIMIZER_SIMULATED_ANNEALING;
    case core::OptimizerKind::kRecordHunt:
      return v1::OPTIMIZER_RECORD_HUNT;
  }
  return v1::OPTIMIZER_UNSPECIFIED;
}

void ToProto(const core::LearnSummary& summary, v1::LearnSummary& out) {
  out.set_strategy(ToProto(summary.strategy));
  out.set_snapshot_count(summary.snapshot_count);
  out.set_object_count(summary.object_count);
  out.set_relation_count(summary.relation_count);
  out.set_ism_count(summary.ism_count);
  out.set_tree_height(summary.tree_height);
  out.set_stored_relation_poses(summary.stored_relation_poses);
  if (summary.optimizer) out.set_optimizer(ToProto(*summary.optimizer));
  out.set_false_positive_rate(summary.false_positive_rate);
  out.set_false_negative_rate(summary.false_negative_rate);
  out.set_mean_recognition_us(summary.mean_recognition_us);
  out.set_evaluations(summary.evaluations);
  out.set_iterations(summary.iterations);
  out.set_test_valid(summary.test_valid);
  out.set_test_invalid(summary.test_invalid);
  out.set_duration_s(summary.duration_s);
  out.set_search_s(summary.search_s);
  out.set_selection_snapshot_count(summary.selection_snapshot_count);
  out.set_termination(summary.termination);
  out.set_brief_report(summary.BriefReport());
}

v1::SceneInstance ToProto(
    const core::SceneInstance& instance, const core::SceneModel& model, int64_t model_version,
    const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects) {
  v1::SceneInstance out;
  out.set_category(instance.category);
  out.set_model_version(model_version);
  out.set_ism(instance.ism);
  out.set_confidence(instance.confidence);
  out.set_coverage(instance.coverage);
  *out.mutable_reference_pose() = ToProto(instance.reference_pose);
  for (const auto& match : instance.matched) {
    auto* m = out.add_matched_objects();
    *m->mutable_model_object() = RefOf(model.objects[match.model_object]);
    m->set_input_index(match.input_index);
    m->mutable_input_object()->set_type(objects[match.input_index].type());
    m->mutable_input_object()->set_id(objects[match.input_index].id());
  }
  for (int missing : instance.missing) *out.add_missing_objects() = RefOf(model.objects[missing]);
  for (const auto& sub : instance.sub_instances) {
    *out.add_sub_instances() = ToProto(sub, model, model_version, objects);
  }
  return out;
}

}  // namespace sightline::convert
