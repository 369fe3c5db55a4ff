// sightline-make-examples: writes the project's own example demonstrations,
// recognition queries and simulated world (examples/README.md),
// deterministically from a seed.

#include <google/protobuf/util/json_util.h>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "examples/generator/make_example_world.h"
#include "formats/demonstration_file.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/recognition.pb.h"

namespace {

namespace v1 = sightline::v1;
namespace formats = sightline::formats;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kTableHeight = 0.75;     // breakfast tables
constexpr double kCounterHeight = 0.90;   // the kitchen counter of the coffee corner
constexpr double kPositionNoise = 0.004;  // σ of the localizer, metres
constexpr double kAngleNoiseDeg = 1.5;    // σ of the localizer per axis
constexpr double kMissingChance = 0.03;   // per object and snapshot

// std's distributions are implementation-defined; these are not, so one seed
// gives the same files with every standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  bool Chance(double p) { return Uniform() < p; }
  // Box–Muller; 1 - Uniform() is in (0, 1], so the logarithm is finite.
  double Normal(double sigma) {
    const double radius = std::sqrt(-2.0 * std::log(1.0 - Uniform()));
    return sigma * radius * std::cos(2.0 * std::numbers::pi * Uniform());
  }
  // Separate statements: the order of evaluation of function arguments is
  // unspecified, and with it the numbers each component gets.
  Eigen::Vector3d Normal3(double sigma) {
    const double x = Normal(sigma);
    const double y = Normal(sigma);
    const double z = Normal(sigma);
    return {x, y, z};
  }

 private:
  std::mt19937_64 engine_;
};

// Independent streams per output, so changing one file's recipe leaves the
// others as they are.
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);  // splitmix64
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// One object of a scene as the demonstrator means to place it, in the
// setting frame: origin on the table top, x to the diner's right, y away
// from the diner, z up.
struct ObjectSpec {
  std::string type;
  std::string id;
  Eigen::Vector3d position;
  double yaw_deg = 0;  // about z; for asymmetric objects local x is their long/front axis
  bool symmetric = false;
  double jitter_m = 0;  // uniform placement variation, ± per horizontal axis
  double yaw_jitter_deg = 0;
};

std::vector<ObjectSpec> BreakfastSetting() {
  return {
      {"Placemat", "1", {0.0, 0.0, 0.001}, 0, false, 0.01, 3},
      {"Plate", "1", {0.0, 0.0, 0.012}, 0, true, 0.015, 0},
      {"Cup", "1", {0.17, 0.19, 0.05}, 0, true, 0.03, 0},
      {"Knife", "1", {0.16, 0.0, 0.006}, 90, false, 0.02, 8},
      {"Fork", "1", {-0.17, 0.0, 0.006}, 90, false, 0.02, 8},
      {"Spoon", "1", {0.21, 0.0, 0.006}, 90, false, 0.02, 8},
  };
}

// Every relation to the Plate is a rotation of a demonstrated one about the
// plate's axis, so it looks right to a star around the (spin-free) plate;
// the relations among the other objects are wrong: fork and knife swapped
// sides, both pointing at the diner, the cup on the left.
std::vector<ObjectSpec> ScrambledBreakfastSetting() {
  return {
      {"Placemat", "1", {0.0, 0.0, 0.001}, 0, false, 0.01, 3},
      {"Plate", "1", {0.0, 0.0, 0.012}, 0, true, 0.015, 0},
      {"Cup", "1", {-0.17, 0.19, 0.05}, 0, true, 0.03, 0},
      {"Knife", "1", {-0.16, 0.0, 0.006}, -90, false, 0.02, 8},
      {"Fork", "1", {0.17, 0.0, 0.006}, -90, false, 0.02, 8},
      {"Spoon", "1", {0.21, 0.0, 0.006}, 90, false, 0.02, 8},
  };
}

// The machine at the back facing the user (local x towards -y).
std::vector<ObjectSpec> CoffeeCorner() {
  return {
      {"CoffeeMachine", "1", {0.0, 0.25, 0.20}, -90, false, 0.01, 3},
      {"Cup", "2", {0.0, 0.12, 0.05}, 0, true, 0.025, 0},
      {"SugarBowl", "1", {0.22, 0.05, 0.04}, 0, true, 0.03, 0},
      {"MilkJug", "1", {-0.20, 0.05, 0.07}, -90, false, 0.03, 20},
  };
}

// Where the demonstrator laid a scene: T_world_setting. Each laying is
// demonstrated with several snapshots.
struct Laying {
  double x, y, z, yaw_deg;
  int snapshots;
};

Eigen::Isometry3d SettingPose(double x, double y, double z, double yaw_deg) {
  return Eigen::Translation3d(x, y, z) *
         Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ());
}

// Rounded so that the files do not depend on the last bits of libm; dividing
// by an exact power of ten gives the double nearest to the short decimal.
double Round(double value, double scale) { return std::round(value * scale) / scale; }

v1::ObjectObservation ToObservation(const ObjectSpec& spec,
                                    const Eigen::Isometry3d& T_world_object) {
  Eigen::Quaterniond q(T_world_object.rotation());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  v1::ObjectObservation observation;
  observation.set_type(spec.type);
  observation.set_id(spec.id);
  const Eigen::Vector3d p = T_world_object.translation();
  auto* position = observation.mutable_pose()->mutable_position();
  position->set_x(Round(p.x(), 1e5));
  position->set_y(Round(p.y(), 1e5));
  position->set_z(Round(p.z(), 1e5));
  auto* orientation = observation.mutable_pose()->mutable_orientation();
  orientation->set_w(Round(q.w(), 1e6));
  orientation->set_x(Round(q.x(), 1e6));
  orientation->set_y(Round(q.y(), 1e6));
  orientation->set_z(Round(q.z(), 1e6));
  return observation;
}

// What a laid scene's poses are: as a noisy localizer reports them, or the
// true placement (a simulated world, whose robot adds its own noise).
enum class Poses { kLocalized, kTrue };

// One snapshot: each object placed with its variation, seen by a noisy
// localizer, and occasionally not seen at all. Every object draws the same
// numbers whether it is kept or not, and whether its noise is applied or
// not, so the streams stay aligned.
std::vector<v1::ObjectObservation> LayScene(const std::vector<ObjectSpec>& specs,
                                            const Eigen::Isometry3d& T_world_setting,
                                            Random& random, double missing_chance,
                                            Poses poses = Poses::kLocalized) {
  std::vector<v1::ObjectObservation> objects;
  for (const ObjectSpec& spec : specs) {
    const double dx = random.Uniform(-spec.jitter_m, spec.jitter_m);
    const double dy = random.Uniform(-spec.jitter_m, spec.jitter_m);
    const double yaw =
        (spec.yaw_deg + random.Uniform(-spec.yaw_jitter_deg, spec.yaw_jitter_deg)) * kDeg;
    const double spin = random.Uniform(0, 2 * std::numbers::pi);
    const Eigen::Vector3d position_noise = random.Normal3(kPositionNoise);
    const Eigen::Vector3d angle_noise = random.Normal3(kAngleNoiseDeg * kDeg);
    const bool missing = random.Chance(missing_chance);

    // Symmetric objects: local Y (the symmetry axis) along world -Z, as the
    // original robot's cups, with a spin about it no localizer can observe.
    const Eigen::Matrix3d R_setting_object =
        spec.symmetric
            ? Eigen::Matrix3d(Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitX()) *
                              Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitY()))
            : Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    Eigen::Isometry3d T_setting_object = Eigen::Isometry3d::Identity();
    T_setting_object.linear() = R_setting_object;
    T_setting_object.translation() = spec.position + Eigen::Vector3d(dx, dy, 0);

    Eigen::Isometry3d T_world_measured = T_world_setting * T_setting_object;
    if (poses == Poses::kTrue) {
      objects.push_back(ToObservation(spec, T_world_measured));
      continue;
    }
    T_world_measured.translation() += position_noise;
    if (angle_noise.norm() > 0) {
      T_world_measured.linear() =
          Eigen::AngleAxisd(angle_noise.norm(), angle_noise.normalized()).toRotationMatrix() *
          T_world_measured.linear();
    }
    if (!missing) objects.push_back(ToObservation(spec, T_world_measured));
  }
  return objects;
}

std::vector<v1::ObjectType> ObjectTypes(const std::vector<ObjectSpec>& specs) {
  std::vector<v1::ObjectType> types;
  for (const ObjectSpec& spec : specs) {
    v1::ObjectType type;
    type.set_type(spec.type);
    if (spec.symmetric) {
      type.set_symmetry(v1::SYMMETRY_AXIAL);
      type.mutable_axis()->set_y(1);
    } else {
      type.set_symmetry(v1::SYMMETRY_NONE);
    }
    types.push_back(type);
  }
  return types;
}

formats::DemonstrationUpload Demonstrate(const std::string& category,
                                         const std::vector<ObjectSpec>& specs,
                                         const std::vector<Laying>& layings, Random& random,
                                         std::uint64_t seed) {
  formats::DemonstrationUpload upload;
  upload.header.set_category(category);
  upload.header.set_source("sightline-make-examples seed " + std::to_string(seed));
  for (const v1::ObjectType& type : ObjectTypes(specs)) *upload.header.add_object_types() = type;
  for (const Laying& laying : layings) {
    const Eigen::Isometry3d T_world_setting =
        SettingPose(laying.x, laying.y, laying.z, laying.yaw_deg);
    for (int i = 0; i < laying.snapshots; ++i) {
      v1::Snapshot snapshot;
      for (auto& object : LayScene(specs, T_world_setting, random, kMissingChance)) {
        *snapshot.add_objects() = std::move(object);
      }
      upload.snapshots.push_back(std::move(snapshot));
    }
  }
  return upload;
}

// Objects that belong to no scene: half on the table around the setting,
// half elsewhere in the room.
std::vector<v1::ObjectObservation> Clutter(const Eigen::Isometry3d& T_world_setting,
                                           Random& random) {
  const std::vector<std::string> types = {"Book",   "Remote",     "Apple",        "Banana",
                                          "Napkin", "SaltShaker", "PepperShaker", "Bowl",
                                          "Jar",    "Glass",      "Bottle",       "Phone"};
  std::vector<v1::ObjectObservation> objects;
  for (std::size_t i = 0; i < types.size(); ++i) {
    const double a = random.Uniform(-180, 180) * kDeg;
    const double b = random.Uniform(0.35, 0.75);
    const double c = random.Uniform(0.0, 1.6);
    const double yaw_deg = random.Uniform(-180, 180);
    const Eigen::Vector3d position =
        i % 2 == 0 ? Eigen::Vector3d(T_world_setting *
                                     Eigen::Vector3d(b * std::cos(a), b * std::sin(a), 0.03))
                   : Eigen::Vector3d(1.0 + 3.0 * std::cos(a), 1.0 + 2.0 * std::sin(a), c);
    const ObjectSpec spec{types[i], "1", Eigen::Vector3d::Zero(), 0, false, 0, 0};
    objects.push_back(
        ToObservation(spec, SettingPose(position.x(), position.y(), position.z(), yaw_deg)));
  }
  return objects;
}

std::vector<v1::ObjectObservation> Without(std::vector<v1::ObjectObservation> objects,
                                           const std::vector<std::string>& types) {
  std::erase_if(objects, [&](const v1::ObjectObservation& o) {
    return std::find(types.begin(), types.end(), o.type()) != types.end();
  });
  return objects;
}

// The same objects seen after moving the whole arrangement rigidly.
std::vector<v1::ObjectObservation> Moved(const std::vector<v1::ObjectObservation>& objects,
                                         const Eigen::Isometry3d& T_new_old) {
  std::vector<v1::ObjectObservation> moved;
  for (const v1::ObjectObservation& o : objects) {
    const auto& p = o.pose().position();
    const auto& q = o.pose().orientation();
    Eigen::Isometry3d T_old_object = Eigen::Isometry3d::Identity();
    T_old_object.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
    T_old_object.linear() =
        Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
    moved.push_back(
        ToObservation({o.type(), o.id(), {}, 0, false, 0, 0}, T_new_old * T_old_object));
  }
  return moved;
}

// formats has no writer for query files; this is the {"objects": [...]}
// form ParseObjectsJson reads, one object per line for readable diffs.
std::string ObjectsJson(const std::vector<v1::ObjectObservation>& objects) {
  std::string text = "{\"objects\":[";
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const v1::ObjectObservation& o = objects[i];
    const auto& p = o.pose().position();
    const auto& q = o.pose().orientation();
    nlohmann::ordered_json object = {{"type", o.type()},
                                     {"id", o.id()},
                                     {"position", {p.x(), p.y(), p.z()}},
                                     {"orientation", {q.w(), q.x(), q.y(), q.z()}}};
    text += (i == 0 ? "\n " : ",\n ") + object.dump();
  }
  text += "]}\n";
  return text;
}

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

// A protobuf message in the JSON mapping the HTTP API takes (docs/http.md).
std::string ProtoJson(const google::protobuf::Message& message) {
  std::string json;
  if (!google::protobuf::util::MessageToJsonString(message, &json).ok())
    throw std::runtime_error("cannot write " + message.GetTypeName() + " as JSON");
  return json;
}

// Request bodies for the curl examples of docs/http.md: the upload of one
// category as UploadDemonstration's JSON array (header, then one batch), and
// a Recognize of a partly seen table.
void WriteHttpExamples(const std::filesystem::path& dir, const formats::DemonstrationUpload& scene,
                       const std::vector<v1::ObjectObservation>& seen) {
  v1::UploadDemonstrationRequest header;
  *header.mutable_header() = scene.header;
  v1::UploadDemonstrationRequest batch;
  for (const v1::Snapshot& snapshot : scene.snapshots)
    *batch.mutable_batch()->add_snapshots() = snapshot;
  WriteFile(dir / ("upload_" + scene.header.category() + ".json"),
            "[" + ProtoJson(header) + ",\n" + ProtoJson(batch) + "]\n");
  v1::RecognizeRequest recognize;
  for (const v1::ObjectObservation& o : seen) *recognize.add_objects() = o;
  WriteFile(dir / "recognize_breakfast_partial.json", ProtoJson(recognize) + "\n");
}

void MakeExamples(const std::filesystem::path& out_dir, std::uint64_t seed) {
  // The demonstrator laid the breakfast table five times, at different seats
  // of two tables; the coffee corner three times on the kitchen counter.
  const std::vector<Laying> breakfast_layings = {
      {2.00, 1.00, kTableHeight, 0, 12},   {2.00, 1.90, kTableHeight, 180, 12},
      {2.55, 1.45, kTableHeight, 90, 12},  {1.45, 1.45, kTableHeight, -90, 12},
      {0.80, -0.60, kTableHeight, 30, 12},
  };
  const std::vector<Laying> coffee_layings = {
      {4.70, 0.40, kCounterHeight, 90, 20},
      {4.70, 2.10, kCounterHeight, 90, 20},
      {3.80, 3.10, kCounterHeight, 180, 20},
  };
  Random breakfast_random(StreamSeed(seed, 0));
  Random coffee_random(StreamSeed(seed, 1));
  const std::vector<formats::DemonstrationUpload> scenes = {
      Demonstrate("breakfast_setting", BreakfastSetting(), breakfast_layings, breakfast_random,
                  seed),
      Demonstrate("coffee_corner", CoffeeCorner(), coffee_layings, coffee_random, seed),
  };
  WriteFile(out_dir / "breakfast.json", formats::WriteDemonstrationJson(scenes));

  // A fresh laying at a spot and angle never demonstrated, seen completely.
  Random query_random(StreamSeed(seed, 2));
  const Eigen::Isometry3d T_world_fresh = SettingPose(-1.20, 3.40, kTableHeight, 37);
  const auto complete = LayScene(BreakfastSetting(), T_world_fresh, query_random, 0);
  const std::filesystem::path queries = out_dir / "queries";
  WriteFile(queries / "breakfast_complete.json", ObjectsJson(complete));
  WriteFile(queries / "breakfast_partial.json", ObjectsJson(Without(complete, {"Cup", "Spoon"})));
  WriteHttpExamples(out_dir / "http", scenes[0], Without(complete, {"Cup", "Spoon"}));

  std::vector<v1::ObjectObservation> cluttered = Without(complete, {"Placemat", "Spoon"});
  Random clutter_random(StreamSeed(seed, 3));
  for (auto& object : Clutter(T_world_fresh, clutter_random))
    cluttered.push_back(std::move(object));
  // A second cup, far away and without an id: it may fill any Cup slot, so a
  // recognizer must prefer the near cup on geometry alone. (With id "1" it
  // would claim the same instance as the near Cup#1, which the API rejects.)
  const ObjectSpec far_cup{"Cup", "", {0, 0, 0.05}, 0, true, 0, 0};
  for (auto& object :
       LayScene({far_cup}, SettingPose(4.0, -0.4, kTableHeight, 0), clutter_random, 0)) {
    cluttered.push_back(std::move(object));
  }
  WriteFile(queries / "breakfast_cluttered.json", ObjectsJson(cluttered));

  // 120° about the vertical through the setting's centre, then 1.5 m along x.
  const Eigen::Isometry3d T_new_old = Eigen::Translation3d(1.5, 0, 0) * T_world_fresh *
                                      Eigen::AngleAxisd(120 * kDeg, Eigen::Vector3d::UnitZ()) *
                                      T_world_fresh.inverse();
  WriteFile(queries / "breakfast_rotated.json", ObjectsJson(Moved(complete, T_new_old)));

  Random scrambled_random(StreamSeed(seed, 4));
  WriteFile(queries / "breakfast_scrambled.json",
            ObjectsJson(LayScene(ScrambledBreakfastSetting(), T_world_fresh, scrambled_random, 0)));

  // Breakfast at one end of a table, the coffee corner at the other.
  Random both_random(StreamSeed(seed, 5));
  auto both =
      LayScene(BreakfastSetting(), SettingPose(2.00, 1.00, kTableHeight, 0), both_random, 0);
  for (auto& object :
       LayScene(CoffeeCorner(), SettingPose(2.80, 1.00, kTableHeight, 0), both_random, 0)) {
    both.push_back(std::move(object));
  }
  WriteFile(queries / "coffee_and_breakfast.json", ObjectsJson(both));

  // The simulated world: one fresh laying of each scene (true poses) at a
  // demonstrated spot, in a kitchen whose table and counter stand where the
  // demonstrator laid them: breakfast at the table's east seat, facing the
  // counter's back, the coffee corner on the counter's far (east) side.
  Random world_random(StreamSeed(seed, 6));
  const Laying& table = breakfast_layings[2];
  const Laying& counter = coffee_layings[0];
  auto world = LayScene(BreakfastSetting(), SettingPose(table.x, table.y, table.z, table.yaw_deg),
                        world_random, 0, Poses::kTrue);
  for (auto& object :
       LayScene(CoffeeCorner(), SettingPose(counter.x, counter.y, counter.z, counter.yaw_deg),
                world_random, 0, Poses::kTrue)) {
    world.push_back(std::move(object));
  }
  WriteFile(out_dir / "worlds" / "breakfast_kitchen.json", ObjectsJson(world));
  std::vector<v1::ObjectType> types;
  for (const auto& scene : scenes) {
    for (const v1::ObjectType& type : scene.header.object_types()) {
      if (std::none_of(types.begin(), types.end(),
                       [&](const v1::ObjectType& t) { return t.type() == type.type(); }))
        types.push_back(type);
    }
  }
  sightline::examples::WriteKitchenEnvironment(out_dir / "env", types, world);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes Sightline's example demonstrations, recognition queries and world."};
  std::string out_dir = ".";
  std::uint64_t seed = 1;
  app.add_option("--out", out_dir,
                 "directory to write breakfast.json, queries/, worlds/ and env/ into")
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed; the same seed writes the same files")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    MakeExamples(out_dir, seed);
  } catch (const std::exception& e) {
    std::cerr << "sightline-make-examples: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
