// The uninformed direct search (core/search/direct_search.h): where its
// hypotheses go, which views cover them, and that planning views on the
// uncovered ones with the next-best-view rating starts near the robot and
// stops once everything reachable is covered.
#include "core/search/direct_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <tuple>

#include "core/next_best_view/next_best_view.h"
#include "core/next_best_view/prediction_cloud.h"
#include "core/search/search_step.h"

namespace sightline::core {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kResolution = 0.05;

// A free room of `size` metres with occupied squares [x0, x1) × [y0, y1).
OccupancyMap Room(double size, const std::vector<Eigen::Vector4d>& occupied) {
  const int n = static_cast<int>(std::lround(size / kResolution));
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(n) * n, 0);
  for (int row = 0; row < n; ++row)
    for (int col = 0; col < n; ++col) {
      const double x = (col + 0.5) * kResolution, y = (row + 0.5) * kResolution;
      for (const Eigen::Vector4d& box : occupied)
        if (x >= box[0] && x < box[1] && y >= box[2] && y < box[3])
          cells[static_cast<std::size_t>(row) * n + col] = 100;
    }
  return OccupancyMap(n, n, kResolution, Eigen::Vector2d::Zero(), 0.0, std::move(cells));
}

std::set<std::tuple<double, double, double>> Places(const std::vector<DirectHypothesis>& hs) {
  std::set<std::tuple<double, double, double>> places;
  for (const DirectHypothesis& h : hs)
    places.insert({h.position.x(), h.position.y(), h.position.z()});
  return places;
}

TEST(DirectHypotheses, WithoutFurnitureEveryOccupiedBinGetsEveryHeightAndDirection) {
  // A 0.5 m square block: 2 × 2 bins of 0.25 m.
  const OccupancyMap map = Room(5.0, {{2.0, 2.5, 2.0, 2.5}});
  const DirectSearchOptions options;
  const auto hypotheses = DirectHypotheses(map, {}, options);
  const int heights = 4;  // 0.45, 0.8, 1.15, 1.5
  EXPECT_EQ(hypotheses.size(), 4u * heights * options.directions);
  for (const DirectHypothesis& h : hypotheses) {
    EXPECT_GE(h.position.x(), 2.0);
    EXPECT_LT(h.position.x(), 2.5);
    EXPECT_GE(h.position.z(), options.min_height - 1e-9);
    EXPECT_LE(h.position.z(), options.max_height + 1e-9);
    EXPECT_NEAR(h.facing.norm(), 1.0, 1e-12);
    EXPECT_FALSE(h.covered());
    // Below the camera's height the hypothesis faces up towards it.
    EXPECT_EQ(h.facing.z() > 0, h.position.z() < options.view_height);
  }
  EXPECT_EQ(Places(hypotheses).size(), 4u * heights);
}

TEST(DirectHypotheses, FurnitureTopsReplaceTheOccupiedCells) {
  const OccupancyMap map = Room(5.0, {{2.0, 2.5, 2.0, 3.0}});
  const DirectSearchOptions options;
  SupportBox table;
  table.centre = {2.25, 2.5, 0.375};
  table.size = {0.5, 1.0, 0.75};
  const auto hypotheses = DirectHypotheses(map, {table}, options);
  EXPECT_EQ(hypotheses.size(), 2u * 4u * options.directions);  // 0.5 × 1.0 m at 0.25 m
  for (const DirectHypothesis& h : hypotheses)
    EXPECT_NEAR(h.position.z(), 0.75 + options.above_surface, 1e-12);
}

TEST(DirectHypotheses, PlacesAndDirectionsNoStandableCellCanSeeAreLeftOut) {
  // The room is occupied but for a free strip along x < 1 m: the block at
  // x >= 4 m is farther than the reach from any cell the base can stand on,
  // and what is left can be seen from the west only.
  const OccupancyMap map = Room(6.0, {{1.0, 6.0, 0.0, 6.0}});
  const DirectSearchOptions options;
  const auto hypotheses = DirectHypotheses(map, {}, options);
  ASSERT_FALSE(hypotheses.empty());
  std::set<double> azimuths;
  for (const DirectHypothesis& h : hypotheses) {
    EXPECT_LT(h.position.x(), 1.0 + options.reach);
    EXPECT_LT(h.facing.x(), 0) << "faces the occupied east";
    azimuths.insert(std::round(std::atan2(h.facing.y(), h.facing.x()) * 180 / kPi));
  }
  // West (180°) and 60° either side of it, from the strip's ends.
  EXPECT_EQ(azimuths, (std::set<double>{-120, 120, 180}));
}

// The camera of a robot whose pivot stands `distance` from `target` along
// the horizontal direction `azimuth`, looking at it.
Eigen::Isometry3d CameraLookingAt(const Eigen::Vector3d& target, double azimuth, double distance) {
  const Eigen::Vector3d eye = target +
                              Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0) * distance +
                              Eigen::Vector3d(0, 0, 1.486 - target.z());
  const Eigen::Vector3d x = (target - eye).normalized();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitZ().cross(x).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, y, x.cross(y);
  T.translation() = eye;
  return T;
}

std::vector<DirectHypothesis> OnePlace(const Eigen::Vector3d& position,
                                       const DirectSearchOptions& options) {
  const OccupancyMap map = Room(5.0, {{2.0, 2.25, 2.0, 2.25}});
  SupportBox box;
  box.centre = {position.x(), position.y(), (position.z() - options.above_surface) / 2};
  box.size = {0.2, 0.2, position.z() - options.above_surface};
  return DirectHypotheses(map, {box}, options);
}

TEST(CoverHypotheses, AViewCoversOnlyTheDirectionsItSeesAPlaceFrom) {
  const DirectSearchOptions options;
  const Eigen::Vector3d place(2.1, 2.1, 0.85);
  auto hypotheses = OnePlace(place, options);
  ASSERT_EQ(hypotheses.size(), static_cast<std::size_t>(options.directions));
  CameraModel camera;
  camera.object_radius[kDirectSearchType] = 0.05;

  // From the direction of hypothesis 0 (azimuth 0): that one only.
  EXPECT_EQ(CoverHypotheses(hypotheses, CameraLookingAt(place, 0.0, 0.9), camera, options, 1), 1);
  EXPECT_EQ(hypotheses[0].covered_by, 1);
  for (std::size_t k = 1; k < hypotheses.size(); ++k) EXPECT_FALSE(hypotheses[k].covered());
  // Again from there: nothing new.
  EXPECT_EQ(CoverHypotheses(hypotheses, CameraLookingAt(place, 0.0, 0.9), camera, options, 2), 0);
  // Looking away from the place covers nothing.
  Eigen::Isometry3d away = CameraLookingAt(place, kPi, 0.9);
  away.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()) * away.linear();
  EXPECT_EQ(CoverHypotheses(hypotheses, away, camera, options, 3), 0);
  // Beyond the far limit: nothing.
  EXPECT_EQ(CoverHypotheses(hypotheses, CameraLookingAt(place, kPi, 2.5), camera, options, 4), 0);
  // Between two directions (30° off each, within the 35° cover angle): both.
  EXPECT_EQ(
      CoverHypotheses(hypotheses, CameraLookingAt(place, kPi / 3 * 3.5, 0.9), camera, options, 5),
      2);
  EXPECT_EQ(hypotheses[3].covered_by, 5);
  EXPECT_EQ(hypotheses[4].covered_by, 5);
}

TEST(DirectSearchProgress, CountsPlacesSeenFromAnyDirection) {
  const DirectSearchOptions options;
  const Eigen::Vector3d place(2.1, 2.1, 0.85);
  auto hypotheses = OnePlace(place, options);
  EXPECT_EQ(Progress(hypotheses).places, 1);
  EXPECT_EQ(Progress(hypotheses).places_seen, 0);
  EXPECT_EQ(UncoveredPoses(hypotheses).size(), hypotheses.size());
  hypotheses[2].covered_by = 7;
  const DirectSearchProgress progress = Progress(hypotheses);
  EXPECT_EQ(progress.covered, 1);
  EXPECT_EQ(progress.places_seen, 1);
  EXPECT_DOUBLE_EQ(progress.ShareSeen(), 1.0);
  const auto poses = UncoveredPoses(hypotheses);
  ASSERT_EQ(poses.size(), hypotheses.size() - 1);
  // Each pose's x axis is its hypothesis' facing (the type's one normal).
  EXPECT_TRUE(poses[2].T_world_object.linear().col(0).isApprox(hypotheses[3].facing, 1e-12));
  EXPECT_EQ(poses[0].type, kDirectSearchType);
}

TEST(DirectSearchRadius, TheLargestSoughtObjectUpToWhatTheCameraHoldsMidRange) {
  CameraModel camera;  // 30° × 20°, 0.4-1.5 m
  camera.object_radius = {{"Marker", 0.0}, {"Cup", 0.05}, {"PlateDeep", 0.16}, {"Placemat", 0.27}};
  // The lab's story_1: markers without a box and one deep plate. The
  // median (0) let a view cover the cupboard's shelf with the plate half
  // out of its frustum.
  EXPECT_DOUBLE_EQ(DirectSearchRadius(camera, {"Marker", "Marker", "Marker", "PlateDeep"}), 0.16);
  EXPECT_DOUBLE_EQ(DirectSearchRadius(camera, {"Marker", "Cup"}), 0.05);
  EXPECT_DOUBLE_EQ(DirectSearchRadius(camera, {}), 0.0);
  // A placemat fits the 20° nowhere: the largest sphere held at 0.95 m.
  EXPECT_NEAR(DirectSearchRadius(camera, {"Cup", "Placemat"}), 0.95 * std::sin(10 * kPi / 180),
              1e-12);
}

TEST(MarkReachable, APlaceNoViewCanFrameIsLeftOutOfTheShareSeen) {
  // A free room with one 0.25 m block: hypotheses at every height.
  const OccupancyMap map = Room(5.0, {{2.0, 2.25, 2.0, 2.25}});
  DirectSearchOptions options;
  auto hypotheses = DirectHypotheses(map, {}, options);
  ASSERT_FALSE(hypotheses.empty());
  CameraModel camera;
  camera.object_radius[kDirectSearchType] = 0.1;
  MarkReachable(hypotheses, map, camera, options);
  for (const DirectHypothesis& h : hypotheses) EXPECT_TRUE(h.reachable) << h.position.z();
  // A camera that cannot tilt below the horizon frames nothing at 0.45 m
  // within its 1.5 m range: 10° below the axis, the place would have to be
  // 5.9 m away.
  options.tilt_min = 0;
  MarkReachable(hypotheses, map, camera, options);
  int unreachable = 0;
  for (const DirectHypothesis& h : hypotheses) {
    if (h.position.z() < 0.5) {
      EXPECT_FALSE(h.reachable);
    }
    unreachable += h.reachable ? 0 : 1;
  }
  ASSERT_GT(unreachable, 0);
  const DirectSearchProgress progress = Progress(hypotheses);
  EXPECT_EQ(progress.unreachable, unreachable);
  EXPECT_EQ(progress.hypotheses + progress.unreachable, static_cast<int>(hypotheses.size()));
  // Every reachable hypothesis covered: all of the reachable space seen.
  for (DirectHypothesis& h : hypotheses)
    if (h.reachable) h.covered_by = 1;
  EXPECT_DOUBLE_EQ(Progress(hypotheses).ShareSeen(), 1.0);
}

// The search loop a robot runs: plan on the uncovered hypotheses, cover
// with the planned camera, until no view is worth it.
struct LoopResult {
  std::vector<Eigen::Vector2d> bases;
  std::vector<DirectHypothesis> hypotheses;
  bool stopped = false;
};

LoopResult RunLoop(const OccupancyMap& map, const std::vector<SupportBox>& furniture,
                   const RobotState& start, int max_views) {
  DirectSearchOptions options;
  LoopResult result;
  result.hypotheses = DirectHypotheses(map, furniture, options);
  NbvProblem problem;
  problem.map = &map;
  problem.camera.object_radius[kDirectSearchType] = 0.05;
  problem.current = start;
  NbvOptions nbv;
  nbv.normal_angle_deg = options.cover_angle_deg;
  const NormalTable normals{{kDirectSearchType, {Eigen::Vector3d::UnitX()}}};
  for (int view = 1; view <= max_views; ++view) {
    const PredictionCloud cloud(UncoveredPoses(result.hypotheses), normals);
    problem.cloud = &cloud;
    const NbvResult next = NextBestView(problem, nbv);
    if (!next.found) {
      result.stopped = true;
      break;
    }
    result.bases.emplace_back(next.robot.x, next.robot.y);
    // A view planned on uncovered hypotheses covers at least one of them:
    // the loop cannot stall on a view that changes nothing.
    EXPECT_GT(
        CoverHypotheses(result.hypotheses, next.T_world_camera, problem.camera, options, view), 0)
        << "view " << view;
    problem.current = next.robot;
  }
  return result;
}

TEST(DirectSearchLoop, LooksAtTheNearTableFirstAndStopsWhenEverythingReachableIsCovered) {
  // Two tables; the robot starts beside the west one.
  const OccupancyMap map = Room(7.0, {{1.5, 2.0, 3.25, 3.75}, {5.0, 5.5, 3.25, 3.75}});
  SupportBox west, east;
  west.centre = {1.75, 3.5, 0.375};
  west.size = {0.5, 0.5, 0.75};
  east = west;
  east.centre.x() = 5.25;
  RobotState start;
  start.x = 1.0;
  start.y = 3.5;
  const LoopResult loop = RunLoop(map, {west, east}, start, 80);
  ASSERT_TRUE(loop.stopped) << "still planning after 80 views";
  ASSERT_FALSE(loop.bases.empty());
  EXPECT_LT(loop.bases.front().x(), 3.5) << "the first view should look at the near table";
  // Every hypothesis of the open room can be seen: all covered.
  const DirectSearchProgress progress = Progress(loop.hypotheses);
  EXPECT_EQ(progress.covered, progress.hypotheses);
  // Both tables, each finished before the other is started would be ideal;
  // at least the robot crosses the room no more than a few times.
  int crossings = 0;
  for (std::size_t i = 1; i < loop.bases.size(); ++i)
    crossings += (loop.bases[i].x() < 3.5) != (loop.bases[i - 1].x() < 3.5) ? 1 : 0;
  EXPECT_LE(crossings, 3);
}

}  // namespace
}  // namespace sightline::core

namespace sightline::core {
namespace {

// The session's policy (search_step.h): with nothing recognized and no
// demonstrated places, the direct search plans the view, and only when the
// session asked for it; its "no view" ends the search.
TEST(SearchStepDirect, TheDirectSearchPlansWhenNothingElseGivesAView) {
  const ViewPlanner plan = [](const std::vector<PredictedPose>&) { return PlannedView{}; };
  const DemonstratedSource demonstrated = [](const std::string&) {
    return std::make_shared<const std::vector<DemonstratedObject>>();
  };
  int direct_calls = 0;
  const DirectPlanner direct = [&] {
    ++direct_calls;
    PlannedView view;
    view.nbv.found = direct_calls == 1;
    if (!view.nbv.found) view.nbv.reason = "every reachable place seen";
    return view;
  };
  SearchStepOptions options;
  options.search_demonstrated_places = true;

  SearchStepResult step = SearchStep({"a"}, {}, {}, options, plan, demonstrated, direct);
  EXPECT_EQ(direct_calls, 0) << "a session without direct_search never plans one";
  EXPECT_FALSE(step.direct);

  options.direct_search = true;
  step = SearchStep({"a"}, {}, {}, options, plan, demonstrated, direct);
  EXPECT_EQ(direct_calls, 1);
  EXPECT_TRUE(step.direct);
  EXPECT_TRUE(step.view.nbv.found);
  EXPECT_FALSE(step.demonstrated);

  step = SearchStep({"a"}, {}, {}, options, plan, demonstrated, direct);
  EXPECT_TRUE(step.direct);
  EXPECT_FALSE(step.view.nbv.found);
  EXPECT_EQ(step.view.nbv.reason, "every reachable place seen");

  // A view on predictions or places wins: the direct search is not asked.
  const ViewPlanner finds = [](const std::vector<PredictedPose>&) {
    PlannedView view;
    view.nbv.found = true;
    return view;
  };
  const DemonstratedSource one_place = [](const std::string&) {
    return std::make_shared<const std::vector<DemonstratedObject>>(
        std::vector<DemonstratedObject>{{"Cup", "1", {Eigen::Isometry3d::Identity()}}});
  };
  step = SearchStep({"a"}, {}, {}, options, finds, one_place, direct);
  EXPECT_EQ(direct_calls, 2) << "asked again";
  EXPECT_FALSE(step.direct);
  EXPECT_TRUE(step.demonstrated);
}

}  // namespace
}  // namespace sightline::core
