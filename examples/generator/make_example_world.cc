#include "examples/generator/make_example_world.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "formats/occupancy_map_file.h"

namespace sightline::examples {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kResolution = 0.05;  // metres per map cell
constexpr double kWallThickness = 0.10;
constexpr double kWallHeight = 2.50;

// A piece of furniture or wall: an axis-aligned footprint and a height. The
// edges lie on the 5 cm grid, so every map cell is inside or outside for
// sure (cell centres are 2.5 cm from any edge).
struct Block {
  std::string name;
  double x0, y0, x1, y1;  // footprint, metres
  double height;
};

// The kitchen–dining room, 6.5 × 5.3 m inside. The dining table holds the
// four demonstrated breakfast seats around (2.0, 1.45); the free-standing
// counter (an island, the user on its east side) holds the first two
// demonstrated coffee corners at x = 4.7 (make_examples.cc). The robot
// (0.55 m clear of everything occupied) can drive all around both.
constexpr double kRoomX0 = 0.0, kRoomY0 = -1.4, kRoomX1 = 6.5, kRoomY1 = 3.9;

std::vector<Block> Kitchen() {
  const double t = kWallThickness;
  return {
      {"Wall_South", kRoomX0 - t, kRoomY0 - t, kRoomX1 + t, kRoomY0, kWallHeight},
      {"Wall_North", kRoomX0 - t, kRoomY1, kRoomX1 + t, kRoomY1 + t, kWallHeight},
      {"Wall_West", kRoomX0 - t, kRoomY0, kRoomX0, kRoomY1, kWallHeight},
      {"Wall_East", kRoomX1, kRoomY0, kRoomX1 + t, kRoomY1, kWallHeight},
      {"Table", 1.25, 0.80, 2.75, 2.10, 0.75},
      {"Counter", 4.15, -0.10, 4.80, 2.50, 0.90},
  };
}

// Rounded so that the files do not depend on the last bits of libm; + 0.0
// turns -0 into 0.
double Round(double value, double scale) { return std::round(value * scale) / scale + 0.0; }

Json Numbers(const Eigen::Vector3d& v, double scale) {
  return Json::array({Round(v.x(), scale), Round(v.y(), scale), Round(v.z(), scale)});
}

// Each key on its own line, and each entry of a list or map under it: short
// lines for readable diffs, without one line per number.
std::string JsonText(const Json& document) {
  std::string text = "{";
  const char* separator = "\n ";
  for (const auto& item : document.items()) {
    text += separator + Json(item.key()).dump() + ": ";
    separator = ",\n ";
    const Json& value = item.value();
    const bool nested = value.is_object()
                            ? !value.empty()
                            : value.is_array() && !value.empty() && value.front().is_structured();
    if (!nested) {
      text += value.dump();
      continue;
    }
    text += value.is_object() ? "{" : "[";
    const char* inner = "\n  ";
    for (const auto& entry : value.items()) {
      text += inner;
      inner = ",\n  ";
      if (value.is_object()) text += Json(entry.key()).dump() + ": ";
      text += entry.value().dump();
    }
    text += value.is_object() ? "\n }" : "\n ]";
  }
  return text + "\n}\n";
}

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

// Walls, table and counter occupied; the rest of the room free. The map
// covers the room and its walls, nothing outside.
v1::OccupancyMap KitchenMap(const std::vector<Block>& blocks) {
  const double x0 = kRoomX0 - kWallThickness, y0 = kRoomY0 - kWallThickness;
  const int width =
      static_cast<int>(std::lround((kRoomX1 - kRoomX0 + 2 * kWallThickness) / kResolution));
  const int height =
      static_cast<int>(std::lround((kRoomY1 - kRoomY0 + 2 * kWallThickness) / kResolution));
  std::string cells(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), '\0');
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const double x = x0 + (col + 0.5) * kResolution, y = y0 + (row + 0.5) * kResolution;
      for (const Block& b : blocks) {
        if (x > b.x0 && x < b.x1 && y > b.y0 && y < b.y1)
          cells[static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(col)] = 100;
      }
    }
  }
  v1::OccupancyMap map;
  map.set_width(width);
  map.set_height(height);
  map.set_resolution(kResolution);
  map.mutable_origin()->mutable_position()->set_x(Round(x0, 1e5));
  map.mutable_origin()->mutable_position()->set_y(Round(y0, 1e5));
  map.mutable_origin()->mutable_orientation()->set_w(1);
  map.set_cells(std::move(cells));
  return map;
}

Json FurnitureBoxes(const std::vector<Block>& blocks) {
  Json boxes = Json::array();
  for (const Block& b : blocks) {
    boxes.push_back({{"model", "example_kitchen"},
                     {"link", b.name},
                     {"center", Numbers({(b.x0 + b.x1) / 2, (b.y0 + b.y1) / 2, b.height / 2}, 1e5)},
                     {"yaw", 0.0},
                     {"size", Numbers({b.x1 - b.x0, b.y1 - b.y0, b.height}, 1e5)}});
  }
  return {{"source", "sightline-make-examples (examples/generator/make_example_world.cc)"},
          {"frame", "the world frame of examples/worlds/*.json"},
          {"yaw_rad", "about +z"},
          {"size", "full box extents (m)"},
          {"boxes", boxes}};
}

// From where a localizer recognizes a type (search.md §2.3).
enum class Views {
  kAround,  // from above and all sides
  kFront,   // only from in front (local +x) and somewhat above or aside
};

// The example types' shapes: half extents of the box around the object's
// origin, in the object frame (examples/README.md, "Conventions").
struct Shape {
  const char* type;
  Eigen::Vector3d half;
  Views views;
};

const Shape kShapes[] = {
    {"Placemat", {0.22, 0.16, 0.002}, Views::kAround},
    {"Plate", {0.13, 0.012, 0.13}, Views::kAround},
    {"Cup", {0.045, 0.05, 0.045}, Views::kAround},
    {"Knife", {0.11, 0.012, 0.006}, Views::kAround},
    {"Fork", {0.095, 0.015, 0.006}, Views::kAround},
    {"Spoon", {0.085, 0.02, 0.008}, Views::kAround},
    {"CoffeeMachine", {0.14, 0.10, 0.18}, Views::kFront},
    {"SugarBowl", {0.05, 0.04, 0.05}, Views::kAround},
    {"MilkJug", {0.07, 0.05, 0.07}, Views::kAround},
};

const Shape& ShapeOf(const std::string& type) {
  for (const Shape& shape : kShapes)
    if (type == shape.type) return shape;
  throw std::runtime_error("no shape for example type " + type);
}

Json Corners(const Eigen::Vector3d& half) {
  Json corners = Json::array();
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d sign(i & 4 ? 1 : -1, i & 2 ? 1 : -1, i & 1 ? 1 : -1);
    corners.push_back(Numbers(half.cwiseProduct(sign), 1e5));
  }
  return corners;
}

// Object-frame unit normals. Axial types have their axis along local Y,
// pointing down in the world, so "up" is -Y and a ring about Y looks the
// same at every spin; the others have local z up.
Json Normals(const v1::ObjectType& type, Views views) {
  constexpr double kDeg = std::numbers::pi / 180;
  std::vector<Eigen::Vector3d> normals;
  if (type.symmetry() == v1::SYMMETRY_AXIAL) {
    // Straight up, and a ring 60° off the axis (30° above the horizon).
    normals.push_back(-Eigen::Vector3d::UnitY());
    for (int k = 0; k < 6; ++k) {
      const double a = 60 * k * kDeg;
      normals.push_back({std::sin(60 * kDeg) * std::cos(a), -std::cos(60 * kDeg),
                         std::sin(60 * kDeg) * std::sin(a)});
    }
  } else if (views == Views::kAround) {
    // Straight up, and tilted 45° to the four sides.
    normals.push_back(Eigen::Vector3d::UnitZ());
    for (int k = 0; k < 4; ++k) {
      const double a = 90 * k * kDeg;
      normals.push_back({std::sin(45 * kDeg) * std::cos(a), std::sin(45 * kDeg) * std::sin(a),
                         std::cos(45 * kDeg)});
    }
  } else {
    // The front, and the front seen from 30° above or 30° to either side.
    for (const auto& [elevation, azimuth] :
         {std::pair{0.0, 0.0}, {30.0, 0.0}, {0.0, 30.0}, {0.0, -30.0}}) {
      normals.push_back({std::cos(elevation * kDeg) * std::cos(azimuth * kDeg),
                         std::cos(elevation * kDeg) * std::sin(azimuth * kDeg),
                         std::sin(elevation * kDeg)});
    }
  }
  Json list = Json::array();
  for (const Eigen::Vector3d& n : normals) list.push_back(Numbers(n, 1e6));
  return list;
}

Json ObjectDatabase(const std::vector<v1::ObjectType>& types) {
  Json objects = Json::object();
  for (const v1::ObjectType& type : types) {
    objects["example/" + type.type()] = {
        {"type", type.type()},
        {"recognizer", "example"},
        {"normals", {{type.type() + ".nv.txt", Normals(type, ShapeOf(type.type()).views)}}},
        {"rotation_invariant", type.symmetry() == v1::SYMMETRY_AXIAL}};
  }
  return {{"source", "sightline-make-examples (examples/generator/make_example_world.cc)"},
          {"note",
           "normals: unit vectors in the object frame from which the type is recognized; "
           "rotation_invariant: axially symmetric about local Y"},
          {"objects", objects}};
}

Json BoundingBoxes(const std::vector<v1::ObjectType>& types) {
  Json corners = Json::object();
  for (const v1::ObjectType& type : types)
    corners[type.type()] = Corners(ShapeOf(type.type()).half);
  return {{"source", "sightline-make-examples (examples/generator/make_example_world.cc)"},
          {"note", "8 corners per type, object frame, metres"},
          {"corners", corners}};
}

// A stereo head like the original robot's, with a wider view; the start
// groups are one pose each: in the aisle between table and counter, and in
// two corners of the room.
Json RobotCameraParams() {
  return {
      {"camera_frustum", {{"fovx", 40}, {"fovy", 30}, {"ncp", 0.4}, {"fcp", 1.8}}},
      {"camera_frustum_units", "fovx/fovy degrees (full angle), ncp/fcp metres"},
      {"ptu_limits_deg", {{"panMin", -30}, {"panMax", 30}, {"tiltMin", -45}, {"tiltMax", 25}}},
      {"start_positions",
       {{"format", "(x m, y m, base yaw deg); PTU (pan deg, tilt deg) from 'orientations'"},
        {"positions", Json::array({Json::array({{3.45, 0.45, 90}}), Json::array({{5.8, 3.3, -135}}),
                                   Json::array({{0.7, -0.8, 45}})})},
        {"orientations", Json::array({{0, -35}})}}},
  };
}

// The world's objects stand on the table or the counter (their centres over
// its footprint, above its top).
void CheckOnFurniture(const std::vector<Block>& blocks,
                      const std::vector<v1::ObjectObservation>& objects) {
  for (const v1::ObjectObservation& object : objects) {
    const auto& p = object.pose().position();
    bool on = false;
    for (const Block& b : blocks) {
      on = on || (!b.name.starts_with("Wall") && p.x() > b.x0 && p.x() < b.x1 && p.y() > b.y0 &&
                  p.y() < b.y1 && p.z() > b.height);
    }
    if (!on)
      throw std::runtime_error("example world: " + object.type() + " " + object.id() +
                               " is not on the table or the counter");
  }
}

}  // namespace

void WriteKitchenEnvironment(const std::filesystem::path& dir,
                             const std::vector<v1::ObjectType>& types,
                             const std::vector<v1::ObjectObservation>& world_objects) {
  const std::vector<Block> blocks = Kitchen();
  CheckOnFurniture(blocks, world_objects);
  WriteFile(dir / "lab_map.json", formats::OccupancyMapJson(KitchenMap(blocks)) + "\n");
  WriteFile(dir / "lab_furniture_boxes.json", JsonText(FurnitureBoxes(blocks)));
  WriteFile(dir / "object_bounding_boxes.json", JsonText(BoundingBoxes(types)));
  WriteFile(dir / "object_database.json", JsonText(ObjectDatabase(types)));
  WriteFile(dir / "robot_camera_params.json", JsonText(RobotCameraParams()));
}

}  // namespace sightline::examples
