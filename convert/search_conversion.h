#pragma once
// API messages of active search (pose prediction, next-best-view, search
// sessions) to core values and back. Degrees in the API, radians in core;
// unset optional fields take the core defaults. Inputs are validated
// (requests/search_validation.h); conversion never fails.

#include <string>
#include <vector>

#include "core/next_best_view/next_best_view.h"
#include "core/predicted_pose.h"
#include "core/search/direct_search.h"
#include "core/search/search_step.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/search.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::convert {

core::CameraModel ToCore(const v1::CameraModel& camera);
core::RobotModel ToCore(const v1::RobotModel& robot);
core::RobotState ToCore(const v1::RobotState& state);
v1::RobotState ToProto(const core::RobotState& state);
core::NbvOptions ToCore(const v1::NbvParameters& parameters);
// The angle within which a searched view rules out a normal (search.md §4).
double InvalidationAngleDeg(const v1::NbvParameters& parameters);

core::PredictedPose ToCore(const v1::PredictedPose& pose);
// `category` names the model of the source instance.
v1::PredictedPose ToProto(const core::PredictedPose& pose, const std::string& category);

core::SearchedView ToCore(const v1::View& view);

// Normals per type of an object database; entries without normals are
// left out (the type is then visible from anywhere). Later entries win.
void MergeNormals(const google::protobuf::RepeatedPtrField<v1::ObjectType>& types,
                  core::NormalTable& table);

void ToProto(const core::NbvResult& result, v1::NextBestViewResponse& out);
void ToProto(const core::PlannedView& view, v1::NextBestViewResponse& out);

core::Completion ToCore(v1::CompletionRule rule);
// A session's next step, as started (StartSearch filled in the defaults).
core::SearchStepOptions StepOptions(const v1::SearchSession& session);
std::vector<core::SupportBox> ToCore(
    const google::protobuf::RepeatedPtrField<v1::Furniture>& furniture);

}  // namespace sightline::convert
