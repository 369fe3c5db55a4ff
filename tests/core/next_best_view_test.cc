// Next-best-view core (search.md §2-§4) on small synthetic maps.
#include "core/next_best_view/next_best_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/next_best_view/camera_model.h"
#include "core/next_best_view/hex_grid.h"
#include "core/next_best_view/occupancy_map.h"
#include "core/next_best_view/prediction_cloud.h"
#include "core/next_best_view/robot_model.h"
#include "core/next_best_view/sphere_samples.h"
#include "core/next_best_view/view_rater.h"

namespace sightline::core {
namespace {

constexpr double kPi = EIGEN_PI;
double Rad(double degrees) { return degrees * kPi / 180.0; }

// A free square room of side `size` metres at the origin, walls one cell thick.
OccupancyMap Room(double size, double resolution = 0.05) {
  const int cells = static_cast<int>(std::lround(size / resolution));
  std::vector<std::uint8_t> data(static_cast<std::size_t>(cells) * cells, 0);
  for (int i = 0; i < cells; ++i) {
    data[static_cast<std::size_t>(i)] = 100;
    data[static_cast<std::size_t>(cells - 1) * cells + i] = 100;
    data[static_cast<std::size_t>(i) * cells] = 100;
    data[static_cast<std::size_t>(i) * cells + cells - 1] = 100;
  }
  return OccupancyMap(cells, cells, resolution, Eigen::Vector2d::Zero(), 0.0, std::move(data));
}

PredictedPose Pose(const std::string& type, const Eigen::Vector3d& p) {
  PredictedPose pose;
  pose.type = type;
  pose.id = "0";
  pose.T_world_object.translation() = p;
  return pose;
}

// n predictions of `type` scattered around `centre` (deterministic).
std::vector<PredictedPose> Cluster(const std::string& type, const Eigen::Vector3d& centre, int n,
                                   double spread, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<PredictedPose> poses;
  for (int i = 0; i < n; ++i)
    poses.push_back(Pose(type, centre + Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng))));
  return poses;
}

RobotModel MildLike() {
  RobotModel robot;
  robot.base_to_pan_tilt = Eigen::Vector3d(0.0, 0.055, 1.486);
  return robot;
}

TEST(NbvRater, CosineFalloff) {
  using nbv_internal::CosineFalloff;
  EXPECT_DOUBLE_EQ(CosineFalloff(0.0, 1.0), 1.0);
  EXPECT_NEAR(CosineFalloff(0.5, 1.0), 0.5, 1e-12);
  EXPECT_EQ(CosineFalloff(1.0, 1.0), 0.0);
  EXPECT_EQ(CosineFalloff(2.0, 1.0), 0.0);
  // Proximity peaks at mid-depth 0.95 m and vanishes at the planes.
  EXPECT_DOUBLE_EQ(nbv_internal::ProximityUtility(0.95, DetectionLimits{}), 1.0);
  EXPECT_NEAR(nbv_internal::ProximityUtility(0.4, DetectionLimits{}), 0.0, 1e-12);
  EXPECT_EQ(nbv_internal::ProximityUtility(0.39, DetectionLimits{}), 0.0);
  EXPECT_NEAR(CosineFalloff(0.3, 1.0), 0.5 + 0.5 * std::cos(0.3 * kPi), 1e-13);
  EXPECT_NEAR(nbv_internal::SideThreshold(CameraModel{}), Rad(10.0), 1e-12);
}

TEST(NbvRater, NormalizerAndSlowerPanTiltAxis) {
  NbvOptions options;
  EXPECT_DOUBLE_EQ(nbv_internal::RatingNormalizer(options), 216.0);
  nbv_internal::MotionCosts motion;
  motion.pan = 0.5;
  motion.tilt = 0.9;
  ViewRating rating = nbv_internal::CombineRating(options, motion, 2.0, 4.0, 0.5);
  EXPECT_DOUBLE_EQ(rating.pan_tilt, 0.5);  // the pan axis moves more
  EXPECT_DOUBLE_EQ(rating.utility_normalized, 0.5);
  EXPECT_NEAR(rating.rating, (60 * 0.5 + 135 + 0.5 + 10 + 10 * 0.5) / 216.0, 1e-12);
  motion.pan = 0.95;
  rating = nbv_internal::CombineRating(options, motion, 2.0, 4.0, 0.5);
  EXPECT_DOUBLE_EQ(rating.pan_tilt, 0.9);
}

TEST(NbvCamera, FrustumAndStereoIntersection) {
  const CameraModel camera;  // stereo pair, 30 x 20 deg, 0.4 .. 1.5 m
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  EXPECT_TRUE(camera.Sees(T, {0.95, 0.0, 0.04}, "A"));
  EXPECT_FALSE(camera.Sees(T, {0.3, 0.0, 0.04}, "A"));
  EXPECT_FALSE(camera.Sees(T, {1.6, 0.0, 0.04}, "A"));
  EXPECT_FALSE(camera.Sees(T, {-0.95, 0.0, 0.0}, "A"));
  // Inside the right lens's frustum but outside the left one's: y = 0.25 at
  // depth 1 is 0.317 from the left lens, beyond 1 * tan(15 deg) = 0.268.
  EXPECT_FALSE(camera.Sees(T, {1.0, 0.25, 0.04}, "A"));
  CameraModel mono = camera;
  mono.lenses = {Eigen::Vector3d::Zero()};
  EXPECT_TRUE(mono.Sees(T, {1.0, 0.25, 0.04}, "A"));
  // The vertical half angle is 10 deg.
  EXPECT_TRUE(mono.Sees(T, {1.0, 0.0, 0.17}, "A"));
  EXPECT_FALSE(mono.Sees(T, {1.0, 0.0, 0.18}, "A"));
  // Per-type limits.
  CameraModel close = camera;
  close.type_limits["Small"] = {0.2, 0.6};
  EXPECT_TRUE(close.Sees(T, {0.3, 0.01, 0.04}, "Small"));
  EXPECT_FALSE(camera.Sees(T, {0.3, 0.01, 0.04}, "Small"));
  EXPECT_FALSE(close.Sees(T, {0.95, 0.0, 0.04}, "Small"));
  EXPECT_TRUE(close.Sees(T, {0.95, 0.0, 0.04}, "Big"));
  // A posed camera: rotate by 90 deg about z and move.
  Eigen::Isometry3d posed = Eigen::Isometry3d::Identity();
  posed.translate(Eigen::Vector3d(1.0, 2.0, 1.0));
  posed.rotate(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(camera.Sees(posed, {1.0, 2.95, 1.04}, "A"));
  EXPECT_FALSE(camera.Sees(posed, {1.95, 2.0, 1.04}, "A"));
}

TEST(NbvCamera, ObjectRadiusMustFitInsideTheFrustum) {
  CameraModel camera;
  camera.lenses = {Eigen::Vector3d::Zero()};
  camera.object_radius["Plate"] = 0.16;
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // At depth 1 the vertical half height is tan(10 deg) = 0.176: the centre
  // of a plate 0.1 up is inside, the plate's top edge would not be.
  EXPECT_TRUE(camera.Sees(T, {1.0, 0.0, 0.1}, "Cup"));
  EXPECT_FALSE(camera.Sees(T, {1.0, 0.0, 0.1}, "Plate"));
  // Centred it fits once the half height exceeds 0.16 / cos(10 deg) = 0.1625.
  EXPECT_FALSE(camera.Sees(T, {0.9, 0.0, 0.0}, "Plate"));
  EXPECT_TRUE(camera.Sees(T, {0.95, 0.0, 0.0}, "Plate"));
  // Near and far move inwards by the radius.
  EXPECT_TRUE(camera.Sees(T, {1.45, 0.0, 0.0}, "Cup"));
  EXPECT_FALSE(camera.Sees(T, {1.45, 0.0, 0.0}, "Plate"));
  // Sideways: half width tan(15 deg) = 0.268 at depth 1.
  EXPECT_TRUE(camera.Sees(T, {1.0, 0.1, 0.0}, "Plate"));
  EXPECT_FALSE(camera.Sees(T, {1.0, 0.11, 0.0}, "Plate"));
  EXPECT_DOUBLE_EQ(camera.RadiusFor("Plate"), 0.16);
  EXPECT_DOUBLE_EQ(camera.RadiusFor("Cup"), 0.0);
}

TEST(NbvRobot, ForwardKinematicsFrames) {
  const RobotModel robot = MildLike();
  RobotState state{1.0, 2.0, kPi / 2, 0.1, 0.2};
  const Eigen::Isometry3d T = robot.CameraPose(state);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1.0 - 0.055, 2.0, 1.486), 1e-12));
  const Eigen::Vector3d axis = T.linear().col(0);
  const Eigen::Vector3d expected(std::cos(0.2) * std::cos(kPi / 2 + 0.1),
                                 std::cos(0.2) * std::sin(kPi / 2 + 0.1), std::sin(0.2));
  EXPECT_TRUE(axis.isApprox(expected, 1e-12)) << axis.transpose();
  EXPECT_NEAR(T.linear().col(1).z(), 0.0, 1e-12);  // no roll: y stays horizontal
}

TEST(NbvRobot, ReachStaysWithinLimitsAndTurnsLeast) {
  const RobotModel robot = MildLike();
  const RobotState current{0.0, 0.0, 0.0, 0.0, 0.0};
  EXPECT_FALSE(robot.Reach({2.0, 0.0}, 0.0, Rad(30.0), current).has_value());
  EXPECT_FALSE(robot.Reach({2.0, 0.0}, 0.0, Rad(-50.0), current).has_value());
  for (double heading : {0.0, 0.3, 1.0, -2.5, 3.1}) {
    for (double tilt : {Rad(-44.0), 0.0, Rad(24.0)}) {
      const auto state = robot.Reach({2.0, 0.5}, heading, tilt, current);
      ASSERT_TRUE(state.has_value());
      EXPECT_GE(state->pan, robot.pan_min);
      EXPECT_LE(state->pan, robot.pan_max);
      EXPECT_GE(state->yaw, 0.0);
      EXPECT_LT(state->yaw, 2 * kPi);
      EXPECT_DOUBLE_EQ(state->tilt, tilt);
      const Eigen::Isometry3d T = robot.CameraPose(*state);
      EXPECT_NEAR(T.translation().x(), 2.0, 1e-9);
      EXPECT_NEAR(T.translation().y(), 0.5, 1e-9);
      const Eigen::Vector3d axis = T.linear().col(0);
      EXPECT_NEAR(std::atan2(axis.y(), axis.x()), nbv_internal::WrapAngle(heading), 1e-9);
      EXPECT_NEAR(std::asin(axis.z()), tilt, 1e-9);
    }
  }
  // Driving straight ahead (+x) to look slightly left: the base keeps its
  // heading along the travel direction and the pan does the rest.
  RobotModel centred;  // pivot above the base centre
  auto state = centred.Reach({2.0, 0.0}, 0.3, 0.0, current);
  ASSERT_TRUE(state.has_value());
  EXPECT_NEAR(state->pan, 0.3, 1e-9);
  EXPECT_NEAR(nbv_internal::WrapAngle(state->yaw), 0.0, 1e-9);
  // Too far left for the pan alone: the pan saturates, the base turns the rest.
  state = centred.Reach({2.0, 0.0}, 1.0, 0.0, current);
  ASSERT_TRUE(state.has_value());
  EXPECT_NEAR(state->pan, centred.pan_max, 1e-9);
  EXPECT_NEAR(state->yaw, 1.0 - centred.pan_max, 1e-9);
}

TEST(NbvRobot, ReachCameraPoseRoundTrip) {
  const RobotModel robot = MildLike();
  const RobotState current{-1.1, -0.34, Rad(110.0), 0.0, 0.0};
  const RobotState target{0.3, 0.7, Rad(200.0), Rad(10.0), Rad(-30.0)};
  const Eigen::Isometry3d T = robot.CameraPose(target);
  const auto state = robot.ReachCameraPose(T, current);
  ASSERT_TRUE(state.has_value());
  const Eigen::Isometry3d reached = robot.CameraPose(*state);
  EXPECT_TRUE(reached.translation().isApprox(T.translation(), 1e-9));
  EXPECT_TRUE(reached.linear().col(0).isApprox(T.linear().col(0), 1e-9));
  // The start pose of the benchmarks: base (-1.1, -0.34) yaw 110 deg.
  EXPECT_TRUE(robot.CameraPose(current).translation().isApprox(
      Eigen::Vector3d(-1.152, -0.359, 1.486), 1e-3));
}

TEST(NbvSampling, HexGridCountsAndSpacing) {
  nbv_internal::HexGridSpec spec;
  spec.radius = 0.15;
  spec.extent = {6.92, 6.92};
  // r = 0.15, h = 0.1299: span x = ceil(3.46 / 0.1299) = 27, y = ceil(1.73 / 0.15) = 12.
  EXPECT_EQ(nbv_internal::HexGridSpan(spec, 1.0), 27);
  const auto grid = nbv_internal::HexGrid({1.0, -2.0}, 1.0, spec);
  EXPECT_EQ(grid.size(), 1u + 2u * 54u * 55u);
  EXPECT_EQ(grid.front(), Eigen::Vector2d(1.0, -2.0));
  // Contracted by 1/4: r = 0.25^0.382 * 0.15 = 0.0882; every point's nearest
  // neighbour is r away.
  const double r = std::pow(0.25, 0.382) * 0.15;
  const auto small = nbv_internal::HexGrid({0.0, 0.0}, 0.25, spec);
  const int span = nbv_internal::HexGridSpan(spec, 0.25);
  EXPECT_EQ(span, static_cast<int>(std::ceil(0.25 * 0.5 * 6.92 / (r * std::cos(kPi / 6)))));
  EXPECT_EQ(small.size(), 1u + 2u * (2u * span) * (2u * span + 1u));
  for (std::size_t i = 1; i < small.size(); i += 97) {
    double nearest = 1e9;
    for (std::size_t j = 1; j < small.size(); ++j) {
      if (j != i) nearest = std::min(nearest, (small[i] - small[j]).norm());
    }
    EXPECT_NEAR(nearest, r, 1e-9);
  }
}

TEST(NbvSampling, GoldenSphereKeepsTheReachableTilts) {
  const auto axes = nbv_internal::GoldenSphereAxes(384);
  ASSERT_EQ(axes.size(), 384u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < axes.size(); ++k) {
    EXPECT_NEAR(axes[k].norm(), 1.0, 1e-12);
    if (k > 0) {
      EXPECT_GT(axes[k].z(), axes[k - 1].z());
    }
    mean += axes[k];
  }
  EXPECT_LT((mean / 384.0).norm(), 0.01);  // uniform: no preferred direction
  const RobotModel robot;
  const auto reachable = nbv_internal::ReachableAxes(axes, robot.tilt_min, robot.tilt_max);
  // (sin 25 + sin 45) / 2 = 56.5 % of 384.
  EXPECT_EQ(reachable.size(), 217u);
  for (const auto& axis : reachable) {
    EXPECT_GE(std::asin(axis.z()), robot.tilt_min);
    EXPECT_LE(std::asin(axis.z()), robot.tilt_max);
  }
}

TEST(NbvMap, DistanceTransformIsExact) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(0, 99);
  const int w = 37, h = 23;
  std::vector<std::uint8_t> data(w * h);
  for (auto& c : data) {
    const int v = cell(rng);
    c = v < 5 ? 100 : (v < 10 ? OccupancyMap::kUnknown : (v < 15 ? 40 : 0));
  }
  const double res = 0.1;
  const OccupancyMap map(w, h, res, {-1.0, 2.0}, 0.0, data);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      double best = std::numeric_limits<double>::infinity();
      for (int r2 = 0; r2 < h; ++r2) {
        for (int c2 = 0; c2 < w; ++c2) {
          const auto v = data[static_cast<std::size_t>(r2 * w + c2)];
          if (v == OccupancyMap::kUnknown || v <= 40) continue;
          best = std::min(best, std::hypot(col - c2, row - r2) * res);
        }
      }
      const Eigen::Vector2d centre(-1.0 + (col + 0.5) * res, 2.0 + (row + 0.5) * res);
      EXPECT_NEAR(map.ObstacleDistance(centre), best, 1e-5) << col << "," << row;
    }
  }
  EXPECT_EQ(map.ObstacleDistance({-1.05, 2.05}), -1.0);
}

TEST(NbvMap, StandableNeedsKnownFreeCellsAndClearance) {
  // 4 x 2 m at 5 cm: a wall at x in [2.0, 2.05), unknown right of x = 3.
  const int w = 80, h = 40;
  std::vector<std::uint8_t> data(w * h, 0);
  for (int row = 0; row < h; ++row) {
    data[static_cast<std::size_t>(row * w + 40)] = 100;
    for (int col = 60; col < w; ++col) data[static_cast<std::size_t>(row * w + col)] = 255;
  }
  data[static_cast<std::size_t>(10 * w + 10)] = 41;  // an obstacle cell at (0.525, 0.525)
  const OccupancyMap map(w, h, 0.05, {0.0, 0.0}, 0.0, data);
  EXPECT_EQ(map.Extent(), Eigen::Vector2d(4.0, 2.0));
  EXPECT_FALSE(map.Standable({1.51, 1.5}, 0.55));  // cell centre 1.525: 0.5 m from the wall
  EXPECT_TRUE(map.Standable({1.41, 1.5}, 0.55));   // 0.6 m
  EXPECT_TRUE(map.Standable({1.51, 1.5}, 0.45));
  EXPECT_FALSE(map.Standable({0.56, 0.52}, 0.06));  // one cell from the obstacle cell
  EXPECT_TRUE(map.Standable({0.56, 0.52}, 0.05));
  // Unknown cells are not standable but are no obstacles either.
  EXPECT_FALSE(map.Standable({3.2, 1.0}, 0.0));
  EXPECT_TRUE(map.Standable({2.96, 1.0}, 0.55));
  EXPECT_FALSE(map.Standable({-0.1, 1.0}, 0.0));
  EXPECT_FALSE(map.Standable({1.0, 2.1}, 0.0));
  // A rotated map: origin yaw 90 deg turns columns into +y.
  const OccupancyMap rotated(w, h, 0.05, {0.0, 0.0}, kPi / 2, data);
  EXPECT_TRUE(rotated.Standable({-1.0, 1.41}, 0.55));
  EXPECT_FALSE(rotated.Standable({-1.0, 1.51}, 0.55));
  EXPECT_FALSE(rotated.Standable({1.0, 1.41}, 0.0));
}

// A room 8 x 8 m; predictions facing -x (towards a robot standing west).
struct Scene {
  OccupancyMap map = Room(8.0);
  NormalTable normals;
  std::vector<PredictedPose> poses;
  NbvProblem problem;

  Scene() {
    normals["Cup"] = {Eigen::Vector3d(-1.0, 0.0, 0.0)};
    normals["Plate"] = {Eigen::Vector3d(-1.0, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0)};
    problem.map = &map;
    problem.robot = MildLike();
    problem.current = RobotState{2.0, 4.0, 0.0, 0.0, 0.0};
  }
};

TEST(NextBestView, LooksAtPredictionsFromTheirRecognizableSide) {
  Scene scene;
  PredictionCloud cloud(Cluster("Cup", {5.0, 4.0, 0.9}, 30, 0.1, 1), scene.normals);
  scene.problem.cloud = &cloud;
  NbvOptions options;
  const NbvResult result = NextBestView(scene.problem, options);
  ASSERT_TRUE(result.found) << result.reason;
  const Eigen::Vector3d c = result.T_world_camera.translation();
  const Eigen::Vector3d to_target = Eigen::Vector3d(5.0, 4.0, 0.9) - c;
  EXPECT_LT(c.x(), 5.0);  // on the recognizable (-x) side
  EXPECT_GT(to_target.norm(), 0.4);
  EXPECT_LT(to_target.norm(), 1.5);
  EXPECT_GT(result.T_world_camera.linear().col(0).dot(to_target.normalized()), std::cos(Rad(10.0)));
  EXPECT_EQ(result.types, std::vector<std::string>{"Cup"});
  EXPECT_GT(result.covered_poses, 10);
  EXPECT_GE(result.iterations, 2);
  EXPECT_GT(result.candidates, 0);
  EXPECT_TRUE(scene.map.Standable({result.robot.x, result.robot.y}, scene.problem.robot.clearance));
  EXPECT_GE(result.robot.pan, scene.problem.robot.pan_min);
  EXPECT_LE(result.robot.pan, scene.problem.robot.pan_max);
  EXPECT_GE(result.robot.tilt, scene.problem.robot.tilt_min);
  EXPECT_LE(result.robot.tilt, scene.problem.robot.tilt_max);
  EXPECT_GT(result.rating.utility, options.min_utility);
  EXPECT_LE(result.rating.utility_normalized, 1.0);
  // RateView scores the same view the same.
  const ViewRating again =
      RateView(scene.problem, options, result.robot, result.types, result.rating.utility_max);
  EXPECT_NEAR(again.rating, result.rating.rating, 1e-9);
  EXPECT_NEAR(again.utility, result.rating.utility, 1e-9);
}

TEST(NextBestView, PredictionsBehindWallsOfClearanceAreUnreachable) {
  Scene scene;
  // Too close to the east wall to stand anywhere in front (east of) them,
  // and facing the wall: no view.
  scene.normals["Cup"] = {Eigen::Vector3d(1.0, 0.0, 0.0)};
  PredictionCloud cloud(Cluster("Cup", {7.7, 4.0, 0.9}, 10, 0.05, 2), scene.normals);
  scene.problem.cloud = &cloud;
  const NbvResult result = NextBestView(scene.problem, NbvOptions{});
  EXPECT_FALSE(result.found);
  EXPECT_EQ(result.reason.rfind("no view is worth it", 0), 0u) << result.reason;
}

TEST(NextBestView, SearchesOnlyTypesWorthTheirRecognitionTime) {
  Scene scene;
  std::vector<PredictedPose> poses = Cluster("Cup", {5.0, 4.0, 0.9}, 40, 0.1, 3);
  // One Plate nearby: adds little utility but a whole recognizer run.
  poses.push_back(Pose("Plate", {5.0, 4.05, 0.9}));
  PredictionCloud few(poses, scene.normals);
  scene.problem.cloud = &few;
  NbvOptions options;
  NbvResult result = NextBestView(scene.problem, options);
  ASSERT_TRUE(result.found) << result.reason;
  EXPECT_EQ(result.types, std::vector<std::string>{"Cup"});
  const double u_max = result.rating.utility_max;
  EXPECT_GT(RateView(scene.problem, options, result.robot, {"Cup"}, u_max).rating,
            RateView(scene.problem, options, result.robot, {"Cup", "Plate"}, u_max).rating);
  // As many Plates as Cups: both are worth searching.
  std::vector<PredictedPose> many = Cluster("Cup", {5.0, 4.0, 0.9}, 40, 0.1, 3);
  for (auto& pose : Cluster("Plate", {5.0, 4.0, 0.9}, 40, 0.1, 4)) many.push_back(pose);
  PredictionCloud both(many, scene.normals);
  scene.problem.cloud = &both;
  result = NextBestView(scene.problem, options);
  ASSERT_TRUE(result.found) << result.reason;
  EXPECT_EQ(result.types, (std::vector<std::string>{"Cup", "Plate"}));
}

TEST(NextBestView, SameResultForAnyThreadCount) {
  Scene scene;
  std::vector<PredictedPose> poses = Cluster("Cup", {5.0, 4.0, 0.9}, 200, 0.4, 5);
  for (auto& pose : Cluster("Plate", {4.0, 5.5, 0.8}, 200, 0.4, 6)) poses.push_back(pose);
  PredictionCloud cloud(poses, scene.normals);
  scene.problem.cloud = &cloud;
  NbvOptions options;
  options.threads = 1;
  const NbvResult one = NextBestView(scene.problem, options);
  ASSERT_TRUE(one.found);
  for (int threads : {2, 3, 8}) {
    options.threads = threads;
    const NbvResult many = NextBestView(scene.problem, options);
    ASSERT_TRUE(many.found);
    EXPECT_EQ(many.robot.x, one.robot.x);
    EXPECT_EQ(many.robot.y, one.robot.y);
    EXPECT_EQ(many.robot.yaw, one.robot.yaw);
    EXPECT_EQ(many.robot.pan, one.robot.pan);
    EXPECT_EQ(many.robot.tilt, one.robot.tilt);
    EXPECT_EQ(many.rating.rating, one.rating.rating);
    EXPECT_EQ(many.types, one.types);
    EXPECT_EQ(many.iterations, one.iterations);
    EXPECT_EQ(many.candidates, one.candidates);
  }
}

TEST(PredictionCloud, WorldNormalsAndPerspectiveInvalidation) {
  NormalTable normals;
  normals["Plate"] = {Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d(0.0, 0.0, -1.0)};
  PredictedPose plate = Pose("Plate", {1.0, 0.0, 0.0});
  // Object z turned onto world -x: the normals face the origin and away.
  plate.T_world_object.linear() =
      Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  PredictionCloud cloud({plate, Pose("Ball", {1.0, 0.02, 0.0}), Pose("Plate", {5.0, 0.0, 0.0})},
                        normals);
  ASSERT_EQ(cloud.points().size(), 3u);
  const auto& p0 = cloud.points()[0];
  EXPECT_EQ(p0.total_normals, 2);
  EXPECT_TRUE(p0.normals[0].isApprox(Eigen::Vector3d(-1.0, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(cloud.points()[1].omnidirectional);
  EXPECT_EQ(cloud.ActiveTypes(), (std::vector<std::string>{"Ball", "Plate"}));

  CameraModel camera;
  camera.lenses = {Eigen::Vector3d::Zero()};
  SearchedView view;  // at the origin looking along +x
  view.types = {"Cup"};
  EXPECT_EQ(cloud.Invalidate(view, camera, 45.0), 0);  // no searched type inside
  view.types = {"Plate", "Ball"};
  EXPECT_EQ(cloud.Invalidate(view, camera, 45.0), 2);  // one normal, one omnidirectional point
  EXPECT_EQ(cloud.points()[0].normals.size(), 1u);     // the far side stays
  EXPECT_TRUE(cloud.points()[0].active);
  EXPECT_TRUE(cloud.points()[0].normals[0].isApprox(Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12));
  EXPECT_FALSE(cloud.points()[1].active);
  EXPECT_TRUE(cloud.points()[2].active);  // outside the frustum
  EXPECT_EQ(cloud.ActiveCount(), 2);
  EXPECT_EQ(cloud.Invalidate(view, camera, 45.0), 0);  // nothing left facing the view
  // From the other side the remaining normal goes too, and the point with it.
  view.T_world_camera.translation() = Eigen::Vector3d(2.0, 0.0, 0.0);
  view.T_world_camera.linear() =
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_EQ(cloud.Invalidate(view, camera, 45.0), 1);
  EXPECT_FALSE(cloud.points()[0].active);
  EXPECT_EQ(cloud.ActiveTypes(), std::vector<std::string>{"Plate"});
}

TEST(PredictionCloud, AViewHoldingOnlyPartOfAnObjectDoesNotRuleItOut) {
  PredictionCloud cloud({Pose("Plate", {1.0, 0.0, 0.1}), Pose("Plate", {1.0, 0.0, 0.0})}, {});
  CameraModel camera;
  camera.lenses = {Eigen::Vector3d::Zero()};
  camera.object_radius["Plate"] = 0.16;
  SearchedView view;
  view.types = {"Plate"};
  EXPECT_EQ(cloud.Invalidate(view, camera, 45.0), 1);
  EXPECT_TRUE(cloud.points()[0].active);  // its top edge was out of the image
  EXPECT_FALSE(cloud.points()[1].active);
}

TEST(NextBestView, InvalidatedViewIsWorthNothingAndSearchEndsWhenCovered) {
  Scene scene;
  std::vector<PredictedPose> poses = Cluster("Cup", {5.0, 4.0, 0.9}, 60, 0.5, 8);
  for (auto& pose : Cluster("Plate", {3.5, 5.5, 0.8}, 60, 0.3, 9)) poses.push_back(pose);
  PredictionCloud cloud(poses, scene.normals);
  scene.problem.cloud = &cloud;
  NbvOptions options;
  NbvResult result = NextBestView(scene.problem, options);
  ASSERT_TRUE(result.found) << result.reason;
  const int active_before = cloud.ActiveCount();
  EXPECT_GT(cloud.Invalidate({result.T_world_camera, result.types}, scene.problem.camera,
                             options.normal_angle_deg),
            0);
  // The normals that made the view worth anything are gone.
  EXPECT_EQ(RateView(scene.problem, options, result.robot, result.types, 1.0).utility, 0.0);
  EXPECT_LE(cloud.ActiveCount(), active_before);
  const NbvResult next = NextBestView(scene.problem, options);
  ASSERT_TRUE(next.found) << next.reason;
  EXPECT_GT(
      (next.T_world_camera.translation() - result.T_world_camera.translation()).norm() +
          (next.T_world_camera.linear().col(0) - result.T_world_camera.linear().col(0)).norm(),
      0.05);
  // Keep searching (moving the robot) until nothing is worth a view.
  int views = 1;
  result = next;
  while (result.found && views < 100) {
    cloud.Invalidate({result.T_world_camera, result.types}, scene.problem.camera,
                     options.normal_angle_deg);
    scene.problem.current = result.robot;
    result = NextBestView(scene.problem, options);
    ++views;
  }
  EXPECT_FALSE(result.found);
  EXPECT_EQ(result.reason.rfind("no view is worth it", 0), 0u) << result.reason;
  EXPECT_LT(views, 100);
}

}  // namespace
}  // namespace sightline::core
