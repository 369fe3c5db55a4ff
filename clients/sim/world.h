#pragma once
// The simulated world (docs/sim.md): the objects file, plus the environment
// directory with the occupancy map, furniture boxes, object bounding boxes,
// the object database (normals) and the robot/camera parameters.

#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "clients/sim/geometry.h"
#include "clients/sim/occupancy_grid.h"
#include "sightline/v1/search.pb.h"

namespace sightline::sim {

// A world or environment file that cannot be used; what() names the file and
// the entry, e.g. "objects[3] (Cup): unknown type (not in the object database)".
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An axis-aligned box turned by `yaw` about z (gazebo furniture links).
struct Box {
  std::string name;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double yaw = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // full extents
  bool IsWall() const { return name.starts_with("Wall"); }
  Eigen::Vector3d ToLocal(const Eigen::Vector3d& p_world) const;
  bool Contains(const Eigen::Vector3d& p_world, double margin = 0) const;
};

// The stereo camera of search.md §2.1 / §6 (defaults: the original's).
struct Camera {
  double fov_x_deg = 30;
  double fov_y_deg = 20;
  double near = 0.4;
  double far = 1.5;
  // In the camera frame (x forward, y left, z up).
  std::vector<Eigen::Vector3d> lenses = {{0, -0.067, 0.04}, {0, 0.086, 0.04}};
};

// What perception knows about one object type.
struct TypeModel {
  std::vector<Eigen::Vector3d> corners;  // object frame; empty: use the centre
  std::vector<Eigen::Vector3d> normals;  // object frame, unit; empty: visible from anywhere
};

struct Environment {
  v1::OccupancyMap map;
  std::shared_ptr<const OccupancyGrid> grid;  // the map with the base's clearance
  std::vector<Box> furniture;
  std::map<std::string, TypeModel> types;  // every type of the object database
  Camera camera;
  RobotGeometry robot;
  std::vector<v1::RobotState> start_poses;  // first pose of each start group, PTU (0, -35)
};

struct WorldObject {
  std::string type;
  std::string id;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
};

struct World {
  std::vector<WorldObject> objects;
  Environment env;
};

// An object over an occupied map cell is inside a wall when its centre is in
// a furniture box named "Wall*" or below this height (higher up, an occupied
// cell is furniture the object stands on).
constexpr double kWallCheckHeight = 0.3;

// Reads the environment directory (file names in docs/sim.md).
Environment LoadEnvironment(const std::filesystem::path& dir);

// Parses and checks the objects of a world file against `env`: known type,
// finite position, non-zero finite quaternion, unique (type, id), not
// inside a wall.
std::vector<WorldObject> ParseWorldObjects(std::string_view text, const Environment& env);

// `env_dir` empty: <directory of world_file>/../env.
World LoadWorld(const std::filesystem::path& world_file, std::filesystem::path env_dir = {});

std::string ReadText(const std::filesystem::path& path);

}  // namespace sightline::sim
