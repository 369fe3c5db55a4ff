#include "clients/sim/world.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "formats/demonstration_file.h"
#include "formats/occupancy_map_file.h"

namespace sightline::sim {
namespace {

using nlohmann::json;

nlohmann::json ParseFile(const std::filesystem::path& path) {
  try {
    return json::parse(ReadText(path));
  } catch (const json::exception& e) {
    throw WorldError(path.string() + ": " + e.what());
  }
}

bool FiniteNumbers(const json& value, std::size_t count) {
  if (!value.is_array() || value.size() != count) return false;
  for (const json& v : value)
    if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
  return true;
}

Eigen::Vector3d Vector(const json& value, const std::string& where) {
  if (!FiniteNumbers(value, 3)) throw WorldError(where + ": expected 3 finite numbers");
  return {value[0].get<double>(), value[1].get<double>(), value[2].get<double>()};
}

std::vector<Box> ParseFurniture(const json& doc, const std::string& file) {
  std::vector<Box> boxes;
  const json& list = doc.at("boxes");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = file + ": boxes[" + std::to_string(i) + "]";
    Box box;
    box.name = list[i].value("link", "");
    box.centre = Vector(list[i].at("center"), where + ".center");
    box.yaw = list[i].value("yaw", 0.0);
    box.size = Vector(list[i].at("size"), where + ".size");
    boxes.push_back(box);
  }
  return boxes;
}

void ParseRobotParams(const json& doc, Environment& env) {
  if (doc.contains("camera_frustum")) {
    const json& f = doc.at("camera_frustum");
    env.camera.fov_x_deg = f.value("fovx", env.camera.fov_x_deg);
    env.camera.fov_y_deg = f.value("fovy", env.camera.fov_y_deg);
    env.camera.near = f.value("ncp", env.camera.near);
    env.camera.far = f.value("fcp", env.camera.far);
  }
  if (doc.contains("ptu_limits_deg")) {
    const json& p = doc.at("ptu_limits_deg");
    env.robot.pan_min_deg = p.value("panMin", env.robot.pan_min_deg);
    env.robot.pan_max_deg = p.value("panMax", env.robot.pan_max_deg);
    env.robot.tilt_min_deg = p.value("tiltMin", env.robot.tilt_min_deg);
    env.robot.tilt_max_deg = p.value("tiltMax", env.robot.tilt_max_deg);
  }
  if (doc.contains("start_positions")) {
    for (const json& group : doc.at("start_positions").at("positions")) {
      if (group.empty()) continue;
      // The original starts every run of a group from its first pose with
      // the PTU at (0, -35) ("orientations" in the same file).
      v1::RobotState state;
      state.set_x(group[0].at(0).get<double>());
      state.set_y(group[0].at(1).get<double>());
      state.set_yaw_deg(group[0].at(2).get<double>());
      state.set_pan_deg(0);
      state.set_tilt_deg(-35);
      env.start_poses.push_back(state);
    }
  }
}

}  // namespace

Eigen::Vector3d Box::ToLocal(const Eigen::Vector3d& p_world) const {
  return Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * (p_world - centre);
}

bool Box::Contains(const Eigen::Vector3d& p_world, double margin) const {
  const Eigen::Vector3d local = ToLocal(p_world);
  return (local.cwiseAbs() - (size / 2 + Eigen::Vector3d::Constant(margin))).maxCoeff() <= 0;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldError(path.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Environment LoadEnvironment(const std::filesystem::path& dir) {
  Environment env;
  const auto map_file = dir / "lab_map.json";
  try {
    env.map = formats::ParseOccupancyMapJson(ReadText(map_file));
    for (const v1::ObjectType& type :
         formats::ParseObjectDatabaseJson(ReadText(dir / "object_database.json"))) {
      TypeModel& model = env.types[type.type()];
      for (const auto& n : type.normals())
        model.normals.push_back(Eigen::Vector3d(n.x(), n.y(), n.z()).normalized());
    }
  } catch (const formats::FormatError& e) {
    throw WorldError(dir.string() + ": " + e.what());
  }
  env.grid = std::make_shared<OccupancyGrid>(env.map);

  const auto boxes_file = dir / "object_bounding_boxes.json";
  const json boxes = ParseFile(boxes_file);
  for (const auto& [type, corners] : boxes.at("corners").items()) {
    auto it = env.types.find(type);
    if (it == env.types.end()) continue;  // a box for a type we cannot place anyway
    std::vector<Eigen::Vector3d> points;
    bool all_zero = true;
    for (std::size_t i = 0; i < corners.size(); ++i) {
      points.push_back(Vector(corners[i], boxes_file.string() + ": corners." + type));
      all_zero = all_zero && points.back().isZero();
    }
    // search.md §6: a box of only zero corners means "use the centre".
    if (!all_zero) it->second.corners = std::move(points);
  }
  const auto furniture_file = dir / "lab_furniture_boxes.json";
  env.furniture = ParseFurniture(ParseFile(furniture_file), furniture_file.string());
  ParseRobotParams(ParseFile(dir / "robot_camera_params.json"), env);
  return env;
}

std::vector<WorldObject> ParseWorldObjects(std::string_view text, const Environment& env) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw WorldError(std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("objects") || !doc.at("objects").is_array())
    throw WorldError("objects: expected an array of objects");
  std::vector<WorldObject> objects;
  const json& list = doc.at("objects");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& entry = list[i];
    std::string where = "objects[" + std::to_string(i) + "]";
    if (!entry.is_object() || !entry.contains("type") || !entry.at("type").is_string() ||
        entry.at("type").get<std::string>().empty())
      throw WorldError(where + ": missing type");
    WorldObject object;
    object.type = entry.at("type").get<std::string>();
    object.id =
        entry.contains("id") && entry.at("id").is_string() ? entry.at("id").get<std::string>() : "";
    where += " (" + object.type + ")";
    if (env.types.count(object.type) == 0)
      throw WorldError(where + ": unknown type (not in the object database)");
    if (!entry.contains("position") || !FiniteNumbers(entry.at("position"), 3))
      throw WorldError(where + ": bad pose: position must be 3 finite numbers");
    if (!entry.contains("orientation") || !FiniteNumbers(entry.at("orientation"), 4))
      throw WorldError(where + ": bad pose: orientation must be 4 finite numbers (w, x, y, z)");
    const json& p = entry.at("position");
    const json& q = entry.at("orientation");
    const Eigen::Quaterniond rotation(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                      q[3].get<double>());
    if (!(rotation.norm() > 1e-9)) throw WorldError(where + ": bad pose: zero quaternion");
    object.T_world_object.translation() =
        Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    object.T_world_object.linear() = rotation.normalized().toRotationMatrix();

    // Inside a wall: the map cell under the centre is occupied and either the
    // centre is inside a wall box or too low to stand on furniture. Neither
    // source alone decides: the furniture boxes of the original lab are
    // rough (markers hang on their surfaces), and an occupied cell under a
    // high object is the table it stands on.
    const Eigen::Vector3d centre = object.T_world_object.translation();
    const auto cell = env.grid->CellAt(centre.head<2>());
    if (cell && env.grid->Occupied(*cell)) {
      for (const Box& box : env.furniture)
        if (box.IsWall() && box.Contains(centre))
          throw WorldError(where + ": inside a wall (" + box.name + ")");
      if (centre.z() < kWallCheckHeight)
        throw WorldError(where + ": inside a wall (occupied map cell, below " +
                         std::to_string(kWallCheckHeight).substr(0, 3) + " m)");
    }
    for (std::size_t j = 0; j < objects.size(); ++j)
      if (objects[j].type == object.type && objects[j].id == object.id)
        throw WorldError(where + ": same type and id as objects[" + std::to_string(j) + "]");
    objects.push_back(object);
  }
  return objects;
}

World LoadWorld(const std::filesystem::path& world_file, std::filesystem::path env_dir) {
  if (env_dir.empty()) env_dir = world_file.parent_path() / ".." / "env";
  World world;
  world.env = LoadEnvironment(env_dir);
  try {
    world.objects = ParseWorldObjects(ReadText(world_file), world.env);
  } catch (const WorldError& e) {
    throw WorldError(world_file.string() + ": " + e.what());
  }
  return world;
}

}  // namespace sightline::sim
