// Next-best-view on the original's lab map and benchmark predictions
// (../shared/data/benchmarks/peer_results_nbv.json describes the inputs).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "core/next_best_view/next_best_view.h"
#include "tests/support/lab_data.h"
#include "tests/support/real_data.h"

namespace sightline::core {
namespace {

constexpr double kPi = EIGEN_PI;

using testing::LoadNormals;
using testing::LoadOccupancyMap;
using testing::LoadPredictedPoses;

// The lab, the robot at the benchmarks' start and its camera.
struct Lab {
  std::filesystem::path dir;
  OccupancyMap map;
  NormalTable normals;
  NbvProblem problem;

  explicit Lab(const std::filesystem::path& data_dir)
      : dir(data_dir),
        map(LoadOccupancyMap(data_dir / "env/lab_map.json")),
        normals(LoadNormals(data_dir / "env/object_database.json")) {
    problem.map = &map;
    problem.robot.base_to_pan_tilt = Eigen::Vector3d(0.0, 0.055, 1.486);
    problem.current = RobotState{-1.1, -0.34, 110.0 * kPi / 180.0, 0.0, 0.0};
  }

  std::vector<PredictedPose> Poses(int n) const {
    return LoadPredictedPoses(dir /
                              ("benchmarks/nbv_predicted_poses_" + std::to_string(n) + ".json"));
  }
};

// How many of the active points some normal of which faces the camera
// (within the normal angle) the view sees, and how many face it at all.
std::pair<int, int> SeenOfFacing(const PredictionCloud& cloud, const CameraModel& camera,
                                 const Eigen::Isometry3d& T, double angle_deg) {
  int seen = 0, facing = 0;
  const double cos_angle = std::cos(angle_deg * kPi / 180.0);
  for (const auto& point : cloud.points()) {
    if (!point.active) continue;
    const Eigen::Vector3d p = point.pose.T_world_object.translation();
    const Eigen::Vector3d to_camera = (T.translation() - p).normalized();
    bool faces = point.omnidirectional;
    for (const auto& n : point.normals) faces = faces || n.dot(to_camera) > cos_angle;
    // Only the depth range the camera could see them in counts.
    const double depth = T.linear().col(0).dot(p - T.translation());
    if (!faces || depth < camera.limits.near || depth > camera.limits.far) continue;
    ++facing;
    if (camera.Sees(T, p, point.pose.type)) ++seen;
  }
  return {seen, facing};
}

TEST(RealDataNbv, ChoosesAStandableViewOfTheFacingPredictions) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  Lab lab(data_dir);
  ASSERT_EQ(lab.normals.at("Cup").size(), 8u);
  ASSERT_EQ(lab.normals.at("PlateDeep").size(), 8u);
  PredictionCloud cloud(lab.Poses(1000), lab.normals);
  lab.problem.cloud = &cloud;
  const Eigen::Vector3d start = lab.problem.robot.CameraPose(lab.problem.current).translation();
  EXPECT_NEAR(start.x(), -1.152, 1e-3);
  EXPECT_NEAR(start.y(), -0.359, 1e-3);
  NbvOptions options;
  options.threads = 2;
  const NbvResult result = NextBestView(lab.problem, options);
  ASSERT_TRUE(result.found) << result.reason;
  const RobotModel& robot = lab.problem.robot;
  EXPECT_TRUE(lab.map.Standable({result.robot.x, result.robot.y}, robot.clearance));
  EXPECT_GE(result.robot.pan, robot.pan_min);
  EXPECT_LE(result.robot.pan, robot.pan_max);
  EXPECT_GE(result.robot.tilt, robot.tilt_min);
  EXPECT_LE(result.robot.tilt, robot.tilt_max);
  EXPECT_EQ(result.types, (std::vector<std::string>{"Cup", "PlateDeep"}));
  EXPECT_GE(result.iterations, 2);
  // The frustum is narrower than the cluster, so "most" is of the facing
  // predictions within its depth range along its axis' slab.
  const auto [seen, facing] =
      SeenOfFacing(cloud, lab.problem.camera, result.T_world_camera, options.normal_angle_deg);
  EXPECT_GT(2 * seen, facing) << seen << " of " << facing;
  EXPECT_EQ(result.covered_poses, seen);
  EXPECT_GT(result.rating.utility, 0.05 * 1000);  // the original: 97.9

  // The original's chosen view rated with our objective is not better.
  Eigen::Isometry3d T_theirs = Eigen::Isometry3d::Identity();
  T_theirs.translation() = Eigen::Vector3d(-1.152, -0.209, 1.486);
  T_theirs.linear() =
      Eigen::Quaterniond(0.5474, -0.2953, 0.2146, 0.7531).normalized().toRotationMatrix();
  const auto theirs = robot.ReachCameraPose(T_theirs, lab.problem.current);
  ASSERT_TRUE(theirs.has_value());
  const ViewRating theirs_rating =
      RateView(lab.problem, options, *theirs, {"Cup", "PlateDeep"}, result.rating.utility_max);
  EXPECT_GE(result.rating.rating, theirs_rating.rating);
  std::printf(
      "ours: camera (%.3f, %.3f, %.3f) rating %.4f utility %.2f covered %d/%d facing; "
      "theirs by our rating %.4f utility %.2f\n",
      result.T_world_camera.translation().x(), result.T_world_camera.translation().y(),
      result.T_world_camera.translation().z(), result.rating.rating, result.rating.utility, seen,
      facing, theirs_rating.rating, theirs_rating.utility);
}

TEST(RealDataNbv, FollowsThePredictions) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  Lab lab(data_dir);
  std::vector<PredictedPose> poses = lab.Poses(1000);
  PredictionCloud cloud(poses, lab.normals);
  lab.problem.cloud = &cloud;
  const NbvResult here = NextBestView(lab.problem, NbvOptions{});
  ASSERT_TRUE(here.found) << here.reason;
  for (PredictedPose& pose : poses) pose.T_world_object.translation().x() += 1.0;
  PredictionCloud shifted(poses, lab.normals);
  lab.problem.cloud = &shifted;
  const NbvResult there = NextBestView(lab.problem, NbvOptions{});
  ASSERT_TRUE(there.found) << there.reason;
  const Eigen::Vector3d moved =
      there.T_world_camera.translation() - here.T_world_camera.translation();
  // The camera follows east; less than the full metre, as it also trades
  // the longer drive for a more oblique look.
  EXPECT_GT(moved.x(), 0.3) << moved.transpose();
  EXPECT_LT(moved.x(), 1.5) << moved.transpose();
  EXPECT_LT(std::abs(moved.y()), 0.5) << moved.transpose();
  EXPECT_GT(there.covered_poses, here.covered_poses / 2);
  // It looks at the shifted cluster, not the old place.
  int old_seen = 0;
  for (const auto& point : cloud.points()) {
    old_seen += lab.problem.camera.Sees(there.T_world_camera,
                                        point.pose.T_world_object.translation(), point.pose.type);
  }
  EXPECT_LT(old_seen, there.covered_poses / 4);
}

TEST(RealDataNbv, SearchedViewsPushTheNextViewElsewhereUntilNothingIsLeft) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  Lab lab(data_dir);
  PredictionCloud cloud(lab.Poses(1000), lab.normals);
  lab.problem.cloud = &cloud;
  NbvOptions options;
  const NbvResult first = NextBestView(lab.problem, options);
  ASSERT_TRUE(first.found) << first.reason;
  const ViewRating before =
      RateView(lab.problem, options, first.robot, first.types, first.rating.utility_max);
  const int deactivated = cloud.Invalidate({first.T_world_camera, first.types}, lab.problem.camera,
                                           options.normal_angle_deg);
  EXPECT_GT(deactivated, first.covered_poses);  // several normals per covered pose
  const ViewRating after =
      RateView(lab.problem, options, first.robot, first.types, first.rating.utility_max);
  EXPECT_LT(after.utility, 0.1 * before.utility);
  const NbvResult second = NextBestView(lab.problem, options);
  ASSERT_TRUE(second.found) << second.reason;
  const double moved =
      (second.T_world_camera.translation() - first.T_world_camera.translation()).norm();
  const double turned = std::acos(std::clamp(
      second.T_world_camera.linear().col(0).dot(first.T_world_camera.linear().col(0)), -1.0, 1.0));
  EXPECT_TRUE(moved > 0.1 || turned > 5.0 * kPi / 180.0) << moved << " m, " << turned << " rad";
  EXPECT_GT(second.rating.utility, after.utility);

  // Search every view the planner proposes, from where it was taken.
  NbvResult result = second;
  int views = 1;
  while (result.found && views < 200) {
    cloud.Invalidate({result.T_world_camera, result.types}, lab.problem.camera,
                     options.normal_angle_deg);
    lab.problem.current = result.robot;
    result = NextBestView(lab.problem, options);
    ++views;
  }
  EXPECT_FALSE(result.found);
  EXPECT_EQ(result.reason.rfind("no view is worth it", 0), 0u) << result.reason;
  std::printf("%d views until: %s (%d of 1000 predictions still active)\n", views,
              result.reason.c_str(), cloud.ActiveCount());
}

}  // namespace
}  // namespace sightline::core
