#pragma once
// The one place where API messages become core values and back. Inputs are
// assumed validated (requests/validation.h); conversion itself never fails.

#include <string>
#include <vector>

#include "core/learner.h"
#include "core/scene_instance.h"
#include "core/scene_model.h"
#include "core/scene_object.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::convert {

Eigen::Vector3d ToCore(const v1::Vector3& v);
void ToProto(const Eigen::Vector3d& v, v1::Vector3& out);

Eigen::Isometry3d ToCore(const v1::Pose& pose);
v1::Pose ToProto(const Eigen::Isometry3d& pose);

core::ObjectObservation ToCore(const v1::ObjectObservation& object);
v1::ObjectObservation ToProto(const core::ObjectObservation& object);
std::vector<core::ObjectObservation> ToCore(
    const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects);
core::Snapshot ToCore(const v1::Snapshot& snapshot);

core::ObjectSymmetry ToCore(const v1::ObjectType& type);
// Entries with SYMMETRY_UNSPECIFIED are skipped; later entries win.
void MergeSymmetries(const google::protobuf::RepeatedPtrField<v1::ObjectType>& types,
                     core::SymmetryTable& table);

core::RecognitionParameters ToCore(const v1::RecognitionParameters& parameters);
v1::RecognitionParameters ToProto(const core::RecognitionParameters& parameters);

core::SceneModel ToCore(const v1::SceneModel& model);
// Fills the model part of `out`; name, version and bookkeeping stay as they are.
void ToProto(const core::SceneModel& model, v1::SceneModel& out);

void ToProto(const core::LearnSummary& summary, v1::LearnSummary& out);

// `objects` are the request's objects the instance's input indices refer to.
v1::SceneInstance ToProto(const core::SceneInstance& instance, const core::SceneModel& model,
                          int64_t model_version,
                          const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects);

v1::TopologyStrategy ToProto(core::TopologyStrategy strategy);
v1::Optimizer ToProto(core::OptimizerKind kind);

}  // namespace sightline::convert
