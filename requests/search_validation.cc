#include "requests/search_validation.h"

#include <cmath>

namespace sightline::requests {
namespace {

bool Finite(double v) { return std::isfinite(v); }

bool Finite(const v1::Vector3& v) { return Finite(v.x()) && Finite(v.y()) && Finite(v.z()); }

grpc::Status ValidateCategories(const google::protobuf::RepeatedPtrField<std::string>& categories,
                                const google::protobuf::Map<std::string, int64_t>& versions,
                                const Limits& limits) {
  for (int i = 0; i < categories.size(); ++i) {
    if (auto s = ValidateName(categories[i], "categories[" + std::to_string(i) + "]", limits);
        !s.ok())
      return s;
  }
  for (const auto& [name, version] : versions) {
    if (auto s = ValidateName(name, "model_versions", limits); !s.ok()) return s;
    if (version < 0) return Invalid("model_versions[" + name + "]", "must not be negative");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateConfidence(double confidence, const std::string& field) {
  if (!Finite(confidence) || confidence < 0.0 || confidence > 1.0)
    return Invalid(field, "must be in [0, 1]");
  return grpc::Status::OK;
}

grpc::Status ValidateFov(bool set, double degrees, const std::string& field) {
  if (set && !(Finite(degrees) && degrees > 0.0 && degrees < 180.0))
    return Invalid(field, "must be an angle in (0, 180) degrees");
  return grpc::Status::OK;
}

grpc::Status ValidateLimits(double near, double far, const std::string& field) {
  if (!Finite(near) || near < 0.0) return Invalid(field + ".near", "must be finite and >= 0");
  if (!Finite(far) || !(far > near)) return Invalid(field + ".far", "must be greater than near");
  return grpc::Status::OK;
}

grpc::Status ValidateAngleRange(bool has_min, double min, bool has_max, double max, double lo,
                                double hi, double default_min, double default_max,
                                const std::string& field_min, const std::string& field_max) {
  if (has_min && !(Finite(min) && min >= lo && min <= hi))
    return Invalid(field_min,
                   "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  if (has_max && !(Finite(max) && max >= lo && max <= hi))
    return Invalid(field_max,
                   "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  if ((has_min ? min : default_min) > (has_max ? max : default_max))
    return Invalid(field_max, "must not be below " + field_min);
  return grpc::Status::OK;
}

grpc::Status ValidatePredictedPoses(
    const google::protobuf::RepeatedPtrField<v1::PredictedPose>& poses, const std::string& field,
    const Limits& limits) {
  if (poses.size() > limits.max_predicted_poses.value)
    return OverLimit(field, poses.size(), limits.max_predicted_poses, "predicted poses");
  for (int i = 0; i < poses.size(); ++i) {
    const std::string path = field + "[" + std::to_string(i) + "]";
    const v1::PredictedPose& p = poses[i];
    if (p.object().type().empty()) return Invalid(path + ".object.type", "must not be empty");
    if (auto s = ValidateText(p.object().type(), path + ".object.type", limits.max_string_length);
        !s.ok())
      return s;
    if (auto s = ValidateText(p.object().id(), path + ".object.id", limits.max_string_length);
        !s.ok())
      return s;
    if (!p.has_pose()) return Invalid(path + ".pose", "is required");
    if (auto s = ValidatePose(p.pose(), path + ".pose"); !s.ok()) return s;
    if (!Finite(p.weight()) || p.weight() < 0.0) return Invalid(path + ".weight", "must be >= 0");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateObjectTypes(const google::protobuf::RepeatedPtrField<v1::ObjectType>& types,
                                 const std::string& field) {
  for (int i = 0; i < types.size(); ++i) {
    const std::string path = field + "[" + std::to_string(i) + "]";
    if (types[i].type().empty()) return Invalid(path + ".type", "must not be empty");
    for (int n = 0; n < types[i].normals_size(); ++n) {
      const v1::Vector3& normal = types[i].normals(n);
      const double norm =
          std::sqrt(normal.x() * normal.x() + normal.y() * normal.y() + normal.z() * normal.z());
      if (!Finite(normal) || !(norm > 1e-9))
        return Invalid(path + ".normals[" + std::to_string(n) + "]", "must be finite and non-zero");
    }
  }
  return grpc::Status::OK;
}

// As many views as the limit allows, each one valid like ReportDetections.view.
grpc::Status ValidateViews(const google::protobuf::RepeatedPtrField<v1::View>& views,
                           const std::string& field, const Limits& limits) {
  if (views.size() > limits.max_searched_views.value)
    return OverLimit(field, views.size(), limits.max_searched_views, "views");
  for (int i = 0; i < views.size(); ++i)
    if (auto s = ValidateView(views[i], field + "[" + std::to_string(i) + "]", limits); !s.ok())
      return s;
  return grpc::Status::OK;
}

}  // namespace

grpc::Status ValidatePredictPoses(const v1::PredictPosesRequest& request, const Limits& limits) {
  if (auto s =
          ValidateObjects(request.objects(), "objects", limits.max_objects_per_request, limits);
      !s.ok())
    return s;
  if (auto s = ValidateCategories(request.categories(), request.model_versions(), limits); !s.ok())
    return s;
  if (request.pose_budget() < 0) return Invalid("pose_budget", "must not be negative");
  if (request.pose_budget() > limits.max_predicted_poses.value)
    return OverLimit("pose_budget", request.pose_budget(), limits.max_predicted_poses,
                     "predicted poses");
  if (auto s = ValidateConfidence(request.min_confidence(), "min_confidence"); !s.ok()) return s;
  if (request.max_instances_per_category() < -1)
    return Invalid("max_instances_per_category", "must be -1 (all), 0 (default 3) or positive");
  return ValidateParameters(request.parameters(), "parameters");
}

grpc::Status ValidateCamera(const v1::CameraModel& camera, const std::string& field) {
  if (auto s = ValidateFov(camera.has_fov_x_deg(), camera.fov_x_deg(), field + ".fov_x_deg");
      !s.ok())
    return s;
  if (auto s = ValidateFov(camera.has_fov_y_deg(), camera.fov_y_deg(), field + ".fov_y_deg");
      !s.ok())
    return s;
  const double near = camera.has_near() ? camera.near() : 0.4;
  const double far = camera.has_far() ? camera.far() : 1.5;
  if (!Finite(near) || near < 0.0) return Invalid(field + ".near", "must be finite and >= 0");
  if (!Finite(far) || !(far > near))
    return Invalid(field + ".far", "must be greater than near (" + std::to_string(near) + " m)");
  constexpr int kMaxLenses = 8;
  if (camera.lenses_size() > kMaxLenses)
    return Invalid(field + ".lenses", "at most " + std::to_string(kMaxLenses) + " lenses");
  for (int i = 0; i < camera.lenses_size(); ++i)
    if (!Finite(camera.lenses(i)))
      return Invalid(field + ".lenses[" + std::to_string(i) + "]", "must be finite");
  for (const auto& [type, limits] : camera.type_limits())
    if (auto s = ValidateLimits(limits.near(), limits.far(), field + ".type_limits[" + type + "]");
        !s.ok())
      return s;
  for (const auto& [type, seconds] : camera.recognition_seconds())
    if (!Finite(seconds) || seconds < 0.0)
      return Invalid(field + ".recognition_seconds[" + type + "]", "must be finite and >= 0");
  for (const auto& [type, radius] : camera.object_radius()) {
    const auto limits = camera.type_limits().find(type);
    const double range = limits != camera.type_limits().end()
                             ? limits->second.far() - limits->second.near()
                             : far - near;
    // A larger sphere fits in no frustum: such a type could never be seen.
    if (!Finite(radius) || radius < 0.0 || 2.0 * radius >= range)
      return Invalid(field + ".object_radius[" + type + "]",
                     "must be finite, >= 0 and below half the detection range (" +
                         std::to_string(range) + " m)");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateRobotModel(const v1::RobotModel& robot, const std::string& field) {
  if (auto s = ValidateAngleRange(robot.has_pan_min_deg(), robot.pan_min_deg(),
                                  robot.has_pan_max_deg(), robot.pan_max_deg(), -180, 180, -20, 20,
                                  field + ".pan_min_deg", field + ".pan_max_deg");
      !s.ok())
    return s;
  if (auto s = ValidateAngleRange(robot.has_tilt_min_deg(), robot.tilt_min_deg(),
                                  robot.has_tilt_max_deg(), robot.tilt_max_deg(), -90, 90, -45, 25,
                                  field + ".tilt_min_deg", field + ".tilt_max_deg");
      !s.ok())
    return s;
  if (!Finite(robot.base_to_pan_tilt()))
    return Invalid(field + ".base_to_pan_tilt", "must be finite");
  if (!Finite(robot.pan_tilt_to_camera()))
    return Invalid(field + ".pan_tilt_to_camera", "must be finite");
  if (robot.has_clearance() && !(Finite(robot.clearance()) && robot.clearance() >= 0.0))
    return Invalid(field + ".clearance", "must be finite and >= 0");
  return grpc::Status::OK;
}

grpc::Status ValidateRobotState(const v1::RobotState& state, const std::string& field) {
  for (const auto& [name, value] : {std::pair{"x", state.x()},
                                    {"y", state.y()},
                                    {"yaw_deg", state.yaw_deg()},
                                    {"pan_deg", state.pan_deg()},
                                    {"tilt_deg", state.tilt_deg()}}) {
    if (!Finite(value)) return Invalid(field + "." + name, "must be finite");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateNbvParameters(const v1::NbvParameters& p, const std::string& field) {
  const std::pair<const char*, std::pair<bool, double>> weights[] = {
      {"utility_weight", {p.has_utility_weight(), p.utility_weight()}},
      {"base_travel_weight", {p.has_base_travel_weight(), p.base_travel_weight()}},
      {"base_rotation_weight", {p.has_base_rotation_weight(), p.base_rotation_weight()}},
      {"pan_weight", {p.has_pan_weight(), p.pan_weight()}},
      {"tilt_weight", {p.has_tilt_weight(), p.tilt_weight()}},
      {"recognition_weight", {p.has_recognition_weight(), p.recognition_weight()}},
      {"epsilon", {p.has_epsilon(), p.epsilon()}},
      {"min_utility", {p.has_min_utility(), p.min_utility()}}};
  for (const auto& [name, value] : weights)
    if (value.first && !(Finite(value.second) && value.second >= 0.0))
      return Invalid(field + "." + name, "must be finite and >= 0");
  if (p.has_utility_weight() && p.utility_weight() == 0.0)
    return Invalid(field + ".utility_weight", "must be positive: without it no view is better");
  auto positive = [](bool has, double v, double max) {
    return !has || (Finite(v) && v > 0.0 && v <= max);
  };
  if (!positive(p.has_travel_sigma(), p.travel_sigma(), 1e3))
    return Invalid(field + ".travel_sigma", "must be in (0, 1000] m");
  if (!positive(p.has_grid_radius(), p.grid_radius(), 10.0))
    return Invalid(field + ".grid_radius", "must be in (0, 10] m");
  if (!positive(p.has_normal_angle_deg(), p.normal_angle_deg(), 180.0))
    return Invalid(field + ".normal_angle_deg", "must be in (0, 180] degrees");
  if (!positive(p.has_invalidation_angle_deg(), p.invalidation_angle_deg(), 180.0))
    return Invalid(field + ".invalidation_angle_deg", "must be in (0, 180] degrees");
  if (p.has_orientations() && (p.orientations() < 1 || p.orientations() > 10000))
    return Invalid(field + ".orientations", "must be in [1, 10000]");
  if (p.has_max_iterations() && (p.max_iterations() < 1 || p.max_iterations() > 100))
    return Invalid(field + ".max_iterations", "must be in [1, 100]");
  return grpc::Status::OK;
}

grpc::Status ValidateView(const v1::View& view, const std::string& field, const Limits& limits) {
  if (auto s = ValidateRobotState(view.robot(), field + ".robot"); !s.ok()) return s;
  if (!view.has_camera_pose()) return Invalid(field + ".camera_pose", "is required");
  if (auto s = ValidatePose(view.camera_pose(), field + ".camera_pose"); !s.ok()) return s;
  for (int i = 0; i < view.object_types_size(); ++i) {
    const std::string& type = view.object_types(i);
    if (type.empty() || static_cast<int>(type.size()) > limits.max_string_length)
      return Invalid(field + ".object_types[" + std::to_string(i) + "]",
                     "must be a non-empty type name");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateOccupancyMap(const v1::OccupancyMap& map, const std::string& field,
                                  const Limits& limits) {
  if (map.width() <= 0 || map.height() <= 0)
    return Invalid(field, "is empty: width and height must be positive (got " +
                              std::to_string(map.width()) + " x " + std::to_string(map.height()) +
                              ")");
  if (map.width() > limits.max_map_side.value)
    return OverLimit(field + ".width", map.width(), limits.max_map_side, "cells");
  if (map.height() > limits.max_map_side.value)
    return OverLimit(field + ".height", map.height(), limits.max_map_side, "cells");
  const long long cells = static_cast<long long>(map.width()) * map.height();
  if (cells > limits.max_map_cells.value)
    return OverLimit(field, cells, limits.max_map_cells, "cells (width * height)");
  if (!(Finite(map.resolution()) && map.resolution() > 0.0 && map.resolution() <= 10.0))
    return Invalid(field + ".resolution", "must be in (0, 10] metres per cell");
  if (!map.has_origin()) return Invalid(field + ".origin", "is required");
  if (auto s = ValidatePose(map.origin(), field + ".origin"); !s.ok()) return s;
  const auto& q = map.origin().orientation();
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (std::abs(q.x()) > 1e-6 * norm || std::abs(q.y()) > 1e-6 * norm)
    return Invalid(field + ".origin.orientation", "may only turn about z (a yaw)");
  if (static_cast<long long>(map.cells().size()) != cells)
    return Invalid(field + ".cells", "holds " + std::to_string(map.cells().size()) +
                                         " bytes, width * height is " + std::to_string(cells));
  for (size_t i = 0; i < map.cells().size(); ++i) {
    const auto value = static_cast<unsigned char>(map.cells()[i]);
    if (value > 100 && value != 255)
      return Invalid(field + ".cells[" + std::to_string(i) + "]",
                     "must be 0..100 or 255 (unknown), got " + std::to_string(value));
  }
  return grpc::Status::OK;
}

grpc::Status ValidateNextBestView(const v1::NextBestViewRequest& request, const Limits& limits) {
  if (auto s = ValidateName(request.environment(), "environment", limits); !s.ok()) return s;
  if (request.environment_version() < 0)
    return Invalid("environment_version", "must not be negative");
  if (auto s = ValidateRobotState(request.robot(), "robot"); !s.ok()) return s;
  if (auto s = ValidateRobotModel(request.robot_model(), "robot_model"); !s.ok()) return s;
  if (auto s = ValidateCamera(request.camera(), "camera"); !s.ok()) return s;
  if (auto s = ValidatePredictedPoses(request.poses(), "poses", limits); !s.ok()) return s;
  if (auto s = ValidateViews(request.searched_views(), "searched_views", limits); !s.ok()) return s;
  if (auto s = ValidateNbvParameters(request.parameters(), "parameters"); !s.ok()) return s;
  return ValidateObjectTypes(request.object_types(), "object_types");
}

grpc::Status ValidateStartSearch(const v1::StartSearchRequest& request, const Limits& limits) {
  if (request.categories().empty()) return Invalid("categories", "name at least one category");
  if (auto s = ValidateCategories(request.categories(), {}, limits); !s.ok()) return s;
  if (auto s = ValidateName(request.environment(), "environment", limits); !s.ok()) return s;
  if (auto s = ValidateRobotModel(request.robot_model(), "robot_model"); !s.ok()) return s;
  if (auto s = ValidateCamera(request.camera(), "camera"); !s.ok()) return s;
  if (auto s = ValidateRobotState(request.robot(), "robot"); !s.ok()) return s;
  if (auto s = ValidateConfidence(request.min_confidence(), "min_confidence"); !s.ok()) return s;
  if (!v1::CompletionRule_IsValid(request.completion()))
    return Invalid("completion", "unknown value " + std::to_string(request.completion()));
  if (!v1::DirectSearch_IsValid(request.direct_search()))
    return Invalid("direct_search", "unknown value " + std::to_string(request.direct_search()));
  if (auto s = ValidateNbvParameters(request.parameters(), "parameters"); !s.ok()) return s;
  if (auto s = ValidateParameters(request.recognition_parameters(), "recognition_parameters");
      !s.ok())
    return s;
  if (request.pose_budget() < 0) return Invalid("pose_budget", "must not be negative");
  if (request.pose_budget() > limits.max_predicted_poses.value)
    return OverLimit("pose_budget", request.pose_budget(), limits.max_predicted_poses,
                     "predicted poses");
  if (auto s = ValidateViews(request.searched_views(), "searched_views", limits); !s.ok()) return s;
  if (request.furniture_size() > limits.max_objects_per_request.value)
    return OverLimit("furniture", request.furniture_size(), limits.max_objects_per_request,
                     "pieces of furniture");
  for (int i = 0; i < request.furniture_size(); ++i) {
    const v1::Furniture& f = request.furniture(i);
    const std::string path = "furniture[" + std::to_string(i) + "]";
    if (!Finite(f.center()) || std::abs(f.center().x()) > kMaxCoordinate ||
        std::abs(f.center().y()) > kMaxCoordinate || std::abs(f.center().z()) > kMaxCoordinate)
      return Invalid(path + ".center", "must be finite and within ±1e4 m");
    if (!Finite(f.yaw_rad())) return Invalid(path + ".yaw_rad", "must be finite");
    if (!Finite(f.size()) || !(f.size().x() > 0) || !(f.size().y() > 0) || !(f.size().z() > 0) ||
        f.size().x() > kMaxCoordinate || f.size().y() > kMaxCoordinate ||
        f.size().z() > kMaxCoordinate)
      return Invalid(path + ".size", "each extent must be > 0 and at most 1e4 m");
  }
  return ValidateObjects(request.objects(), "objects", limits.max_objects_per_request, limits);
}

grpc::Status ValidateReportDetections(const v1::ReportDetectionsRequest& request,
                                      const Limits& limits) {
  if (auto s = ValidateId(request.session_id(), "session_id", limits); !s.ok()) return s;
  if (!request.has_view()) return Invalid("view", "is required: the view the detections come from");
  if (auto s = ValidateView(request.view(), "view", limits); !s.ok()) return s;
  return ValidateObjects(request.objects(), "objects", limits.max_objects_per_request, limits);
}

}  // namespace sightline::requests
