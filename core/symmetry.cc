#include "core/symmetry.h"

#include <cmath>
#include <numbers>

namespace sightline::core {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kMinAnchorDistance = 1e-3;

// Angle in degrees between two unit vectors, stable near 0 and 180.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

}  // namespace

double OrientationDeviationDeg(const Eigen::Matrix3d& R_world_observed,
                               const Eigen::Matrix3d& R_world_expected,
                               const ObjectSymmetry& symmetry) {
  switch (symmetry.symmetry) {
    case Symmetry::kSpherical:
      return 0.0;
    case Symmetry::kAxial:
      return AngleDeg(R_world_observed * symmetry.axis, R_world_expected * symmetry.axis);
    case Symmetry::kNone:
      break;
  }
  // 2·atan2(|v|, |w|) of the relative quaternion identifies q and -q.
  const Eigen::Quaterniond q(R_world_expected.transpose() * R_world_observed);
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())) * kRadToDeg;
}

std::optional<Eigen::Isometry3d> AnchoredFrame(const Eigen::Isometry3d& T_world_object,
                                               const ObjectSymmetry& symmetry,
                                               const Eigen::Vector3d& anchor_world) {
  const Eigen::Vector3d d = anchor_world - T_world_object.translation();
  Eigen::Isometry3d frame = T_world_object;
  if (symmetry.symmetry == Symmetry::kSpherical) {
    Eigen::Vector3d x(d.x(), d.y(), 0.0);
    if (x.norm() < kMinAnchorDistance) return std::nullopt;
    x.normalize();
    const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
    frame.linear().col(0) = x;
    frame.linear().col(1) = z.cross(x);
    frame.linear().col(2) = z;
    return frame;
  }
  const Eigen::Matrix3d& R = T_world_object.linear();
  const Eigen::Vector3d a = R * symmetry.axis;
  const Eigen::Vector3d d_perp = d - d.dot(a) * a;
  if (d_perp.norm() < kMinAnchorDistance) return std::nullopt;
  const Eigen::Vector3d w = R * symmetry.axis.unitOrthogonal();
  const double phi = std::atan2(a.dot(w.cross(d_perp)), w.dot(d_perp));
  frame.linear() = R * Eigen::AngleAxisd(phi, symmetry.axis).toRotationMatrix();
  return frame;
}

Eigen::Isometry3d SnapToObject(const Eigen::Isometry3d& frame, const Eigen::Isometry3d& object,
                               const ObjectSymmetry& symmetry) {
  Eigen::Isometry3d snapped = frame;
  snapped.translation() = object.translation();
  if (symmetry.symmetry == Symmetry::kAxial) {
    const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(
        frame.linear() * symmetry.axis, object.linear() * symmetry.axis);
    snapped.linear() = turn.toRotationMatrix() * frame.linear();
  }
  return snapped;
}

}  // namespace sightline::core
