#include "server/next_view.h"

#include <utility>

#include "convert/search_conversion.h"
#include "core/next_best_view/next_best_view.h"

namespace sightline::server {

core::PlannedView PlanView(const EnvironmentCache::Entry& environment,
                           std::vector<core::PredictedPose> poses, const core::NormalTable& normals,
                           const v1::RobotState& robot, const v1::RobotModel& robot_model,
                           const v1::CameraModel& camera,
                           const google::protobuf::RepeatedPtrField<v1::View>& searched_views,
                           const v1::NbvParameters& parameters, int threads) {
  core::PredictionCloud cloud(std::move(poses), normals);
  core::NbvProblem problem;
  problem.cloud = &cloud;
  problem.map = &environment.map;
  problem.robot = convert::ToCore(robot_model);
  problem.camera = convert::ToCore(camera);
  problem.current = convert::ToCore(robot);
  const double invalidation_deg = convert::InvalidationAngleDeg(parameters);
  for (const v1::View& view : searched_views)
    cloud.Invalidate(convert::ToCore(view), problem.camera, invalidation_deg);
  core::NbvOptions options = convert::ToCore(parameters);
  options.threads = threads;
  return {core::NextBestView(problem, options), cloud.ActiveCount()};
}

v1::NextBestViewResponse PlanNextView(
    const EnvironmentCache::Entry& environment, std::vector<core::PredictedPose> poses,
    const core::NormalTable& normals, const v1::RobotState& robot,
    const v1::RobotModel& robot_model, const v1::CameraModel& camera,
    const google::protobuf::RepeatedPtrField<v1::View>& searched_views,
    const v1::NbvParameters& parameters, int threads) {
  v1::NextBestViewResponse response;
  convert::ToProto(PlanView(environment, std::move(poses), normals, robot, robot_model, camera,
                            searched_views, parameters, threads),
                   response);
  return response;
}

}  // namespace sightline::server
