#include "convert/search_conversion.h"

#include <numbers>

#include "convert/proto_conversion.h"

namespace sightline::convert {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

double Deg(double radians) { return radians / kRadPerDeg; }

}  // namespace

core::CameraModel ToCore(const v1::CameraModel& camera) {
  core::CameraModel out;
  if (camera.has_fov_x_deg()) out.fov_x_deg = camera.fov_x_deg();
  if (camera.has_fov_y_deg()) out.fov_y_deg = camera.fov_y_deg();
  if (camera.has_near()) out.limits.near = camera.near();
  if (camera.has_far()) out.limits.far = camera.far();
  if (!camera.lenses().empty()) {
    out.lenses.clear();
    for (const v1::Vector3& lens : camera.lenses()) out.lenses.push_back(ToCore(lens));
  }
  for (const auto& [type, limits] : camera.type_limits())
    out.type_limits[type] = {limits.near(), limits.far()};
  for (const auto& [type, seconds] : camera.recognition_seconds())
    out.recognition_seconds[type] = seconds;
  for (const auto& [type, radius] : camera.object_radius()) out.object_radius[type] = radius;
  return out;
}

core::RobotModel ToCore(const v1::RobotModel& robot) {
  core::RobotModel out;
  if (robot.has_pan_min_deg()) out.pan_min = robot.pan_min_deg() * kRadPerDeg;
  if (robot.has_pan_max_deg()) out.pan_max = robot.pan_max_deg() * kRadPerDeg;
  if (robot.has_tilt_min_deg()) out.tilt_min = robot.tilt_min_deg() * kRadPerDeg;
  if (robot.has_tilt_max_deg()) out.tilt_max = robot.tilt_max_deg() * kRadPerDeg;
  if (robot.has_base_to_pan_tilt()) out.base_to_pan_tilt = ToCore(robot.base_to_pan_tilt());
  if (robot.has_pan_tilt_to_camera()) out.pan_tilt_to_camera = ToCore(robot.pan_tilt_to_camera());
  if (robot.has_clearance()) out.clearance = robot.clearance();
  return out;
}

core::RobotState ToCore(const v1::RobotState& state) {
  return {state.x(), state.y(), state.yaw_deg() * kRadPerDeg, state.pan_deg() * kRadPerDeg,
          state.tilt_deg() * kRadPerDeg};
}

v1::RobotState ToProto(const core::RobotState& state) {
  v1::RobotState out;
  out.set_x(state.x);
  out.set_y(state.y);
  out.set_yaw_deg(Deg(state.yaw));
  out.set_pan_deg(Deg(state.pan));
  out.set_tilt_deg(Deg(state.tilt));
  return out;
}

core::NbvOptions ToCore(const v1::NbvParameters& p) {
  core::NbvOptions out;
  if (p.has_utility_weight()) out.utility_weight = p.utility_weight();
  if (p.has_base_travel_weight()) out.base_travel_weight = p.base_travel_weight();
  if (p.has_base_rotation_weight()) out.base_rotation_weight = p.base_rotation_weight();
  if (p.has_pan_weight()) out.pan_weight = p.pan_weight();
  if (p.has_tilt_weight()) out.tilt_weight = p.tilt_weight();
  if (p.has_recognition_weight()) out.recognition_weight = p.recognition_weight();
  if (p.has_travel_sigma()) out.travel_sigma = p.travel_sigma();
  if (p.has_grid_radius()) out.grid_radius = p.grid_radius();
  if (p.has_orientations()) out.orientations = p.orientations();
  if (p.has_epsilon()) out.epsilon = p.epsilon();
  if (p.has_max_iterations()) out.max_iterations = p.max_iterations();
  if (p.has_normal_angle_deg()) out.normal_angle_deg = p.normal_angle_deg();
  if (p.has_min_utility()) out.min_utility = p.min_utility();
  return out;
}

double InvalidationAngleDeg(const v1::NbvParameters& parameters) {
  constexpr double kDefault = 45.0;  // the original's perspective updater
  return parameters.has_invalidation_angle_deg() ? parameters.invalidation_angle_deg() : kDefault;
}

core::PredictedPose ToCore(const v1::PredictedPose& pose) {
  return {pose.object().type(), pose.object().id(), ToCore(pose.pose()), pose.weight(),
          pose.instance_index()};
}

v1::PredictedPose ToProto(const core::PredictedPose& pose, const std::string& category) {
  v1::PredictedPose out;
  out.mutable_object()->set_type(pose.type);
  out.mutable_object()->set_id(pose.id);
  *out.mutable_pose() = ToProto(pose.T_world_object);
  out.set_weight(pose.weight);
  out.set_category(category);
  out.set_instance_index(pose.instance);
  return out;
}

core::SearchedView ToCore(const v1::View& view) {
  return {ToCore(view.camera_pose()),
          std::vector<std::string>(view.object_types().begin(), view.object_types().end())};
}

void MergeNormals(const google::protobuf::RepeatedPtrField<v1::ObjectType>& types,
                  core::NormalTable& table) {
  for (const v1::ObjectType& type : types) {
    if (type.normals().empty()) continue;
    std::vector<Eigen::Vector3d>& normals = table[type.type()];
    normals.clear();
    for (const v1::Vector3& n : type.normals()) normals.push_back(ToCore(n).normalized());
  }
}

void ToProto(const core::NbvResult& result, v1::NextBestViewResponse& out) {
  out.set_found(result.found);
  out.set_reason(result.reason);
  out.set_iterations(result.iterations);
  out.set_candidates(result.candidates);
  if (!result.found) return;
  v1::View& view = *out.mutable_view();
  *view.mutable_robot() = ToProto(result.robot);
  *view.mutable_camera_pose() = ToProto(result.T_world_camera);
  for (const std::string& type : result.types) view.add_object_types(type);
  v1::ViewRating& rating = *out.mutable_rating();
  rating.set_utility(result.rating.utility);
  rating.set_utility_normalized(result.rating.utility_normalized);
  rating.set_base_travel(result.rating.base_travel);
  rating.set_base_rotation(result.rating.base_rotation);
  rating.set_pan_tilt(result.rating.pan_tilt);
  rating.set_recognition(result.rating.recognition);
  rating.set_rating(result.rating.rating);
  rating.set_travel_distance(result.rating.travel_distance);
  out.set_covered_poses(result.covered_poses);
}

void ToProto(const core::PlannedView& view, v1::NextBestViewResponse& out) {
  ToProto(view.nbv, out);
  out.set_active_poses(view.active_poses);
}

core::Completion ToCore(v1::CompletionRule rule) {
  return rule == v1::ANY_CATEGORY ? core::Completion::kAnyCategory
                                  : core::Completion::kAllCategories;
}

std::vector<core::SupportBox> ToCore(
    const google::protobuf::RepeatedPtrField<v1::Furniture>& furniture) {
  std::vector<core::SupportBox> boxes;
  for (const v1::Furniture& f : furniture)
    boxes.push_back({Eigen::Vector3d(f.center().x(), f.center().y(), f.center().z()), f.yaw_rad(),
                     Eigen::Vector3d(f.size().x(), f.size().y(), f.size().z())});
  return boxes;
}

core::SearchStepOptions StepOptions(const v1::SearchSession& session) {
  core::SearchStepOptions out;
  out.judge.min_confidence = session.min_confidence();
  out.judge.completion = ToCore(session.completion());
  out.pose_budget = session.pose_budget();
  out.seed = session.seed();
  out.step = session.views_requested();
  out.search_demonstrated_places = session.search_demonstrated_places();
  out.direct_search = session.direct_search();
  return out;
}

}  // namespace sightline::convert
