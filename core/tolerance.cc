#include "core/tolerance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sightline::core {
namespace {

// The edges as multiples of the root-mean-square error the noise makes: a
// relation of a correctly placed object is within the inner edge in about
// 99 % of cases (the error is nearly a 3-D Gaussian), within the outer
// edge practically always.
constexpr double kInner = 2.0;
constexpr double kOuter = 3.0;
// Demonstrated relations within these shares of the inner edges are merged
// (RelationMergeRadius): of the judge's, and of graded recognition's for a
// member with more than kRecordedRelations.
constexpr double kMergeShare = 0.05;
constexpr double kRecordedMergeShare = 0.5;
constexpr size_t kRecordedRelations = 500;
// In or out, with nothing fixed, these fixed tolerances: learning judges
// noise-free mixtures of demonstrated relations, where what counts as
// another arrangement is a matter of the scene, not of a detector, and a
// relation must be judged the same from either of its objects.
constexpr double kJudgedBinSize = 0.1;  // metres
constexpr double kJudgedAngle = 30.0;   // degrees
// No tolerance below these, so an exact detector over one demonstration
// still accepts what rounding moves.
constexpr double kLeastDistance = 1e-4;  // metres
constexpr double kLeastAngle = 1e-3;     // radians

ToleranceBand Band(double spread, double error) {
  // Demonstrations that show a few distinct arrangements have their
  // nearest other relation in another arrangement: the spread counts for
  // at most the error the noise makes.
  spread = std::min(spread, error);
  const double inner = std::sqrt(spread * spread + kInner * kInner * error * error);
  const double outer = std::sqrt(spread * spread + kOuter * kOuter * error * error);
  return {inner, outer};
}

}  // namespace

Tolerances::Tolerances(const RecognitionParameters& parameters, bool graded)
    : position_sigma_(parameters.detector_noise.position_m),
      angle_sigma_(parameters.detector_noise.angle_deg * std::numbers::pi / 180.0),
      fixed_radius_(0.5 * std::sqrt(3.0) *
                    (parameters.bin_size > 0.0 || graded ? parameters.bin_size : kJudgedBinSize)),
      fixed_angle_(
          (parameters.max_angle_deg > 0.0 || graded ? parameters.max_angle_deg : kJudgedAngle) *
          std::numbers::pi / 180.0),
      graded_(graded) {}

ToleranceBand Tolerances::Position(double distance, double spread, double frame_share) const {
  if (fixed_radius_ > 0.0)
    return {fixed_radius_, graded_ ? fixed_radius_ * kOuter / kInner : fixed_radius_};
  // Expected squared error of the relation's translation: each of the two
  // positions' three coordinates, plus the reference turned by the angle
  // error about a random axis, which moves a point at `distance` by
  // distance * angle * sin(angle to the axis), 2/3 in the mean square.
  const double turned = distance * angle_sigma_ * frame_share;
  const double error =
      std::sqrt(6.0 * position_sigma_ * position_sigma_ + 2.0 / 3.0 * turned * turned);
  ToleranceBand band = Band(spread, error);
  band.inner = std::max(band.inner, kLeastDistance);
  band.outer = graded_ ? std::max(band.outer, 2.0 * kLeastDistance) : band.inner;
  return band;
}

ToleranceBand Tolerances::Angle(double spread) const {
  ToleranceBand band;
  if (fixed_angle_ > 0.0) {
    band = {fixed_angle_, fixed_angle_ * kOuter / kInner};
  } else {
    // Two orientations' errors compose: sqrt(2) of one.
    band = Band(spread, std::sqrt(2.0) * angle_sigma_);
    band.inner = std::max(band.inner, kLeastAngle);
    band.outer = std::max(band.outer, 2.0 * kLeastAngle);
  }
  band.inner = std::min(band.inner, std::numbers::pi);
  band.outer = graded_ ? std::min(band.outer, std::numbers::pi) : band.inner;
  return band;
}

bool Tolerances::OrientationMatters(double distance) const {
  const double turned = distance * angle_sigma_;
  return fixed_radius_ == 0.0 &&
         2.0 / 3.0 * turned * turned > 6.0 * position_sigma_ * position_sigma_;
}

RelationMerge RelationMergeRadius(const RecognitionParameters& parameters, bool judging,
                                  size_t count) {
  const bool recording = !judging && count > kRecordedRelations;
  const Tolerances tolerances(parameters, /*graded=*/recording);
  const double share = recording ? kRecordedMergeShare : kMergeShare;
  return {share * tolerances.Position(0.0, 0.0).inner, share * tolerances.Angle(0.0).inner,
          recording};
}

}  // namespace sightline::core
