#include "core/point_grid.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace sightline::core {
namespace {

std::vector<int> BruteForce(const std::vector<Eigen::Vector3d>& points,
                            const Eigen::Vector3d& centre, double radius) {
  std::vector<int> out;
  for (size_t i = 0; i < points.size(); ++i) {
    if ((points[i] - centre).squaredNorm() <= radius * radius) out.push_back(static_cast<int>(i));
  }
  return out;
}

TEST(PointGrid, FindsExactlyThePointsWithinTheRadiusInAscendingOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-5.0, 5.0);
  std::uniform_real_distribution<double> radius(0.0, 3.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i)
    points.emplace_back(coordinate(rng), coordinate(rng), 0.1 * coordinate(rng));
  // Duplicates and points on cell boundaries.
  points.push_back(points.front());
  points.emplace_back(0.5, 0.5, 0.0);
  points.emplace_back(-0.5, -0.5, 0.0);
  for (double cell : {0.05, 0.5, 2.0}) {
    const PointGrid grid(points, cell);
    std::vector<int> found;
    for (int q = 0; q < 300; ++q) {
      const Eigen::Vector3d centre(coordinate(rng), coordinate(rng), 0.0);
      const double r = radius(rng);
      grid.Within(centre, r, found);
      EXPECT_EQ(found, BruteForce(points, centre, r)) << "cell " << cell << ", radius " << r;
    }
    grid.Within({0.0, 0.0, 0.0}, 0.5 * std::sqrt(2.0), found);
    EXPECT_EQ(found, BruteForce(points, {0.0, 0.0, 0.0}, 0.5 * std::sqrt(2.0)));
  }
}

TEST(PointGrid, FarAndNonFiniteCoordinatesNeitherOverflowNorMatch) {
  const double huge = 1e300;
  const std::vector<Eigen::Vector3d> points = {
      {0.0, 0.0, 0.0}, {huge, 0.0, 0.0}, {-huge, huge, 0.0}, {1.0, 0.0, 0.0}};
  const PointGrid grid(points, 0.1);
  std::vector<int> found;
  grid.Within({0.0, 0.0, 0.0}, 1.5, found);
  EXPECT_EQ(found, (std::vector<int>{0, 3}));
  grid.Within({huge, 0.0, 0.0}, 1.0, found);
  EXPECT_EQ(found, (std::vector<int>{1}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  grid.Within({nan, 0.0, 0.0}, 1.0, found);
  EXPECT_TRUE(found.empty());
  grid.Within({0.0, 0.0, 0.0}, 0.0, found);
  EXPECT_EQ(found, (std::vector<int>{0}));
}

}  // namespace
}  // namespace sightline::core
