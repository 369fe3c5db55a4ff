#pragma once
// One next-best-view planning step from API messages: the predictions with
// their normals, the searched views ruling them out, the NBV search on the
// environment's map. Shared by NextBestView and the search sessions.

#include <vector>

#include "core/next_best_view/prediction_cloud.h"
#include "core/predicted_pose.h"
#include "core/search/direct_search.h"
#include "core/search/search_step.h"
#include "server/environment_cache.h"
#include "sightline/v1/recognition.pb.h"

namespace sightline::server {

core::PlannedView PlanView(const EnvironmentCache::Entry& environment,
                           std::vector<core::PredictedPose> poses, const core::NormalTable& normals,
                           const v1::RobotState& robot, const v1::RobotModel& robot_model,
                           const v1::CameraModel& camera,
                           const google::protobuf::RepeatedPtrField<v1::View>& searched_views,
                           const v1::NbvParameters& parameters, int threads);

// PlanView as the API's response.
v1::NextBestViewResponse PlanNextView(
    const EnvironmentCache::Entry& environment, std::vector<core::PredictedPose> poses,
    const core::NormalTable& normals, const v1::RobotState& robot,
    const v1::RobotModel& robot_model, const v1::CameraModel& camera,
    const google::protobuf::RepeatedPtrField<v1::View>& searched_views,
    const v1::NbvParameters& parameters, int threads);

// The direct search's options for a session's robot and camera (their base
// clearance, pan/tilt height and mid detection distance).
core::DirectSearchOptions DirectOptions(const v1::RobotModel& robot_model,
                                        const v1::CameraModel& camera);

// `camera` as the direct search reads it: a view must hold
// core::DirectSearchRadius of `types` around a hypothesis.
core::CameraModel DirectCamera(const v1::CameraModel& camera,
                               const std::vector<std::string>& types);

// The direct search's view: `hypotheses` less those `searched_views`
// covered, planned with `parameters` as core::DirectSearchNbvOptions, on
// DirectCamera. `progress` is
// what the searched views covered. Found false: nothing coverable is left.
core::PlannedView PlanDirectView(const EnvironmentCache::Entry& environment,
                                 const std::vector<core::DirectHypothesis>& hypotheses,
                                 const std::vector<std::string>& types, const v1::RobotState& robot,
                                 const v1::RobotModel& robot_model, const v1::CameraModel& camera,
                                 const google::protobuf::RepeatedPtrField<v1::View>& searched_views,
                                 const v1::NbvParameters& parameters, int threads,
                                 core::DirectSearchProgress& progress);

}  // namespace sightline::server
