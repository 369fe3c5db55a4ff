#include "core/symmetry.h"

#include <gtest/gtest.h>

#include <numbers>

namespace sightline::core {
namespace {

constexpr double kPi = std::numbers::pi;
const ObjectSymmetry kAxialY{Symmetry::kAxial, Eigen::Vector3d::UnitY()};

Eigen::Isometry3d Pose(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

TEST(OrientationDeviation, AxialIgnoresSpinButNotTilt) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d spun =
      R * Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_NEAR(OrientationDeviationDeg(spun, R, kAxialY), 0.0, 1e-9);
  EXPECT_NEAR(OrientationDeviationDeg(spun, R, {}), 2.0 * 180.0 / kPi, 1e-9);
  const Eigen::Matrix3d tilted =
      R * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(OrientationDeviationDeg(tilted, R, kAxialY), 0.5 * 180.0 / kPi, 1e-9);
  EXPECT_EQ(OrientationDeviationDeg(tilted, R, {Symmetry::kSpherical, {}}), 0.0);
}

TEST(AnchoredFrame, KeepsPositionAndAxisAndPointsAtTheAnchor) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Isometry3d cup = Pose({1, 2, 0.75}, R);
  const auto frame = AnchoredFrame(cup, kAxialY, {1.5, 2.0, 0.8});
  ASSERT_TRUE(frame.has_value());
  EXPECT_TRUE(frame->translation().isApprox(cup.translation()));
  EXPECT_TRUE((frame->linear() * kAxialY.axis).isApprox(R * kAxialY.axis));
  const Eigen::Vector3d reference_direction = frame->linear() * kAxialY.axis.unitOrthogonal();
  EXPECT_TRUE(reference_direction.isApprox(Eigen::Vector3d::UnitX(), 1e-9));
}

TEST(AnchoredFrame, DoesNotDependOnTheObservedSpinAndTurnsWithTheScene) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d anchor(0.3, -0.2, 0.1);
  const auto a = AnchoredFrame(Pose({0, 0, 0}, R), kAxialY, anchor);
  const auto b = AnchoredFrame(
      Pose({0, 0, 0}, R * Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY())), kAxialY, anchor);
  ASSERT_TRUE(a && b);
  EXPECT_TRUE(a->isApprox(*b, 1e-9));
  // Turning cup and anchor together about the vertical turns the frame with them.
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto c = AnchoredFrame(turn * Pose({0, 0, 0}, R), kAxialY, turn * anchor);
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->isApprox(turn * *a, 1e-9));
}

TEST(AnchoredFrame, AnAnchorOnTheAxisCannotFixTheSpin) {
  const Eigen::Isometry3d cup = Pose({0, 0, 0}, Eigen::Matrix3d::Identity());
  EXPECT_FALSE(AnchoredFrame(cup, kAxialY, {0, 0.5, 0}).has_value());
}

}  // namespace
}  // namespace sightline::core
