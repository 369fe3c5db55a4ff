#include "core/relation_merge.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/symmetry.h"

namespace sightline::core {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

Eigen::Isometry3d Pose(const Eigen::Vector3d& t, double angle, const Eigen::Vector3d& axis) {
  return MakePose(t, Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())));
}

// Noisy copies of `arrangements` relations: what a recording that holds
// each arrangement for many frames gives one member.
std::vector<Eigen::Isometry3d> Recording(const std::vector<Eigen::Isometry3d>& arrangements,
                                         int frames, double sigma_m, double sigma_deg,
                                         unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> position(0.0, sigma_m), angle(0.0, sigma_deg * kDegree),
      gaussian;
  std::vector<Eigen::Isometry3d> out;
  for (int f = 0; f < frames; ++f) {
    const Eigen::Isometry3d& held = arrangements[f * arrangements.size() / frames];
    const Eigen::Vector3d axis(gaussian(rng), gaussian(rng), gaussian(rng));
    Eigen::Isometry3d noisy =
        held * Pose({position(rng), position(rng), position(rng)}, angle(rng), axis);
    out.push_back(noisy);
  }
  return out;
}

// The worst over `given` of the distance to its nearest kept relation, in
// units of the bounds (> 1 breaks them): position, orientation, and for an
// asymmetric object where the reference lands seen from it.
double WorstDistance(const std::vector<Eigen::Isometry3d>& given,
                     const std::vector<Eigen::Isometry3d>& kept, const ObjectSymmetry& compare,
                     double radius, double angle) {
  double worst = 0.0;
  for (const Eigen::Isometry3d& r : given) {
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Isometry3d& k : kept) {
      double d = (r.translation() - k.translation()).norm() / radius;
      if (!IsSymmetric(compare)) {
        const Eigen::Vector3d vote_r = r.inverse(Eigen::Isometry).translation();
        const Eigen::Vector3d vote_k = k.inverse(Eigen::Isometry).translation();
        d = std::max(d, (vote_r - vote_k).norm() / radius);
      }
      const double a = OrientationDeviationDeg(r.linear(), k.linear(), compare) * kDegree / angle;
      if (d <= 1.0 && a <= 1.0) best = std::min(best, std::max(d, a));
    }
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(MergeRelations, EveryGivenRelationIsWithinTheBoundsOfAKeptOne) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> place(-0.5, 0.5), turn(-3.0, 3.0);
    std::vector<Eigen::Isometry3d> arrangements;
    for (int i = 0; i < 6; ++i)
      arrangements.push_back(Pose({place(rng), place(rng), place(rng)}, turn(rng), {0, 0, 1}));
    const auto given = Recording(arrangements, 600, 0.01, 2.0, seed);
    for (const ObjectSymmetry& compare :
         {ObjectSymmetry{}, ObjectSymmetry{Symmetry::kAxial, Eigen::Vector3d::UnitZ()},
          ObjectSymmetry{Symmetry::kSpherical, Eigen::Vector3d::UnitY()}}) {
      const auto kept = MergeRelations(given, {0.03, 4.0 * kDegree, true}, compare);
      EXPECT_LE(WorstDistance(given, kept, compare, 0.03, 4.0 * kDegree), 1.0 + 1e-9)
          << "seed " << seed << ", symmetry " << static_cast<int>(compare.symmetry);
      EXPECT_LT(kept.size(), given.size());
    }
  }
}

TEST(MergeRelations, NoisyCopiesOfAFewArrangementsBecomeTheirMeans) {
  const std::vector<Eigen::Isometry3d> arrangements = {Pose({0.3, 0.0, 0.0}, 0.0, {0, 0, 1}),
                                                       Pose({0.0, 0.4, 0.1}, 1.0, {0, 0, 1}),
                                                       Pose({-0.2, -0.2, 0.0}, 2.0, {1, 0, 0})};
  // Noise at a third of the bounds, as a detector within its declared noise
  // gives relations against bounds of half the inner tolerance edge.
  const auto kept =
      MergeRelations(Recording(arrangements, 3000, 0.01, 1.5, 7), {0.05, 8.0 * kDegree, true}, {});
  EXPECT_LE(kept.size(), 3u * 3u) << kept.size();
  for (const Eigen::Isometry3d& arrangement : arrangements) {
    EXPECT_TRUE(std::any_of(kept.begin(), kept.end(), [&](const Eigen::Isometry3d& k) {
      return (k.translation() - arrangement.translation()).norm() < 0.02;
    })) << "no kept relation near the arrangement's centre";
  }
}

TEST(MergeRelations, RelationsFartherApartThanTheBoundsAreAllKept) {
  std::vector<Eigen::Isometry3d> given;
  for (int i = 0; i < 10; ++i) given.push_back(Pose({0.06 * i, 0.0, 0.0}, 0.0, {0, 0, 1}));
  for (int i = 0; i < 10; ++i) given.push_back(Pose({0.0, 1.0, 0.0}, 0.15 * i, {0, 0, 1}));
  for (bool means : {false, true})
    EXPECT_EQ(MergeRelations(given, {0.04, 5.0 * kDegree, means}, {}).size(), given.size());
}

TEST(MergeRelations, AnAxialObjectsSpinDoesNotKeepItsCopiesApart) {
  std::vector<Eigen::Isometry3d> given;
  for (int i = 0; i < 36; ++i)
    given.push_back(Pose({0.2, 0.0, 0.0}, 10.0 * i * kDegree, {0, 1, 0}));
  EXPECT_EQ(MergeRelations(given, {0.01, 1.0 * kDegree, true},
                           {Symmetry::kAxial, Eigen::Vector3d::UnitY()})
                .size(),
            1u);
  EXPECT_EQ(MergeRelations(given, {0.01, 1.0 * kDegree, true}, {}).size(), given.size());
}

TEST(MergeRelations, NoBoundsKeepEverything) {
  const std::vector<Eigen::Isometry3d> given(5, Eigen::Isometry3d::Identity());
  EXPECT_EQ(MergeRelations(given, {0.0, 0.0, true}, {}).size(), given.size());
}

}  // namespace
}  // namespace sightline::core
