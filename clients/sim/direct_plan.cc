#include "clients/sim/direct_plan.h"

#include <algorithm>

#include "clients/sim/strategy.h"
#include "convert/occupancy_map_conversion.h"
#include "convert/search_conversion.h"

namespace sightline::sim {
namespace {

std::vector<core::SupportBox> Furniture(const Environment& env) {
  std::vector<core::SupportBox> boxes;
  for (const Box& box : env.furniture)
    if (!box.IsWall()) boxes.push_back({box.centre, box.yaw, box.size});
  return boxes;
}

}  // namespace

DirectPlan::DirectPlan(const Environment& env, const SearchGoal& goal,
                       core::DirectSearchOptions options)
    : env_(env),
      environment_(goal.environment),
      options_(options),
      camera_(convert::ToCore(CameraMessage(env, goal.types))) {
  options_.clearance = env.grid->clearance();
  options_.view_height = env.robot.base_to_pan_tilt.z();
  options_.view_distance = (env.camera.near + env.camera.far) / 2;
  options_.tilt_min = env.robot.tilt_min_deg * 3.14159265358979323846 / 180.0;
  options_.tilt_max = env.robot.tilt_max_deg * 3.14159265358979323846 / 180.0;
  radius_ = core::DirectSearchRadius(camera_, goal.types);
  camera_.object_radius[core::kDirectSearchType] = radius_;
  const core::OccupancyMap map = convert::ToCore(env.map);
  hypotheses_ = core::DirectHypotheses(map, Furniture(env), options_);
  core::MarkReachable(hypotheses_, map, camera_, options_);
}

v1::NextBestViewResponse DirectPlan::Next(ServerClient& client, const v1::RobotState& robot) const {
  v1::NextBestViewRequest request;
  request.set_environment(environment_);
  *request.mutable_robot() = robot;
  *request.mutable_robot_model() = RobotModelMessage(env_);
  *request.mutable_camera() = CameraMessage(env_, {});
  (*request.mutable_camera()->mutable_object_radius())[core::kDirectSearchType] = radius_;
  // The hypothesis type's one normal is its x axis; it is valued and ruled
  // out within the cover angle, as Cover does.
  v1::ObjectType& type = *request.add_object_types();
  type.set_type(core::kDirectSearchType);
  v1::Vector3& normal = *type.add_normals();
  normal.set_x(1);
  request.mutable_parameters()->set_normal_angle_deg(options_.cover_angle_deg);
  request.mutable_parameters()->set_invalidation_angle_deg(options_.cover_angle_deg);
  request.mutable_parameters()->set_min_utility(
      core::DirectSearchNbvOptions({}, options_).min_utility);
  for (const core::PredictedPose& pose : core::UncoveredPoses(hypotheses_)) {
    v1::PredictedPose& out = *request.add_poses();
    out.mutable_object()->set_type(pose.type);
    *out.mutable_pose() = ToPose(pose.T_world_object);
    out.set_weight(1);
  }
  if (request.poses().empty()) {
    v1::NextBestViewResponse none;
    none.set_reason("every hypothesis is covered");
    return none;
  }
  return client.NextBestView(request);
}

int DirectPlan::Cover(const Eigen::Isometry3d& T_world_camera, int view) {
  return core::CoverHypotheses(hypotheses_, T_world_camera, camera_, options_, view);
}

void DirectPlan::CoverViews(const Episode& episode) {
  for (; covered_views_ < static_cast<int>(episode.views().size()); ++covered_views_) {
    const ViewRecord& record = episode.views()[static_cast<std::size_t>(covered_views_)];
    if (record.reachable) Cover(record.T_world_camera, record.index);
  }
}

}  // namespace sightline::sim
