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

core::DirectSearchOptions DirectOptions(const v1::RobotModel& robot_model,
                                        const v1::CameraModel& camera) {
  const core::RobotModel robot = convert::ToCore(robot_model);
  const core::CameraModel core_camera = convert::ToCore(camera);
  core::DirectSearchOptions options;
  options.clearance = robot.clearance;
  options.view_height = robot.base_to_pan_tilt.z();
  options.view_distance = (core_camera.limits.near + core_camera.limits.far) / 2;
  options.tilt_min = robot.tilt_min;
  options.tilt_max = robot.tilt_max;
  return options;
}

core::CameraModel DirectCamera(const v1::CameraModel& camera,
                               const std::vector<std::string>& types) {
  core::CameraModel core_camera = convert::ToCore(camera);
  core_camera.object_radius[core::kDirectSearchType] = core::DirectSearchRadius(core_camera, types);
  return core_camera;
}

core::PlannedView PlanDirectView(const EnvironmentCache::Entry& environment,
                                 const std::vector<core::DirectHypothesis>& hypotheses,
                                 const std::vector<std::string>& types, const v1::RobotState& robot,
                                 const v1::RobotModel& robot_model, const v1::CameraModel& camera,
                                 const google::protobuf::RepeatedPtrField<v1::View>& searched_views,
                                 const v1::NbvParameters& parameters, int threads,
                                 core::DirectSearchProgress& progress) {
  const core::DirectSearchOptions direct = DirectOptions(robot_model, camera);
  core::NbvProblem problem;
  problem.map = &environment.map;
  problem.robot = convert::ToCore(robot_model);
  problem.camera = DirectCamera(camera, types);
  problem.current = convert::ToCore(robot);
  std::vector<core::DirectHypothesis> uncovered = hypotheses;
  for (int i = 0; i < searched_views.size(); ++i)
    core::CoverHypotheses(uncovered, convert::ToCore(searched_views[i]).T_world_camera,
                          problem.camera, direct, i + 1);
  progress = core::Progress(uncovered);
  const core::PredictionCloud cloud(core::UncoveredPoses(uncovered), core::DirectSearchNormals());
  problem.cloud = &cloud;
  core::NbvOptions options = core::DirectSearchNbvOptions(convert::ToCore(parameters), direct);
  options.threads = threads;
  core::PlannedView planned{core::NextBestView(problem, options), cloud.ActiveCount()};
  if (!planned.nbv.found)
    planned.nbv.reason = "every reachable place seen (" + planned.nbv.reason + ")";
  return planned;
}

}  // namespace sightline::server
