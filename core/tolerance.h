#pragma once
// How far an observed relation between two objects may be from a
// demonstrated one and still support it (docs/api.md, "Tolerances").
//
// A detector's error in each object's position and orientation moves the
// relation between two objects: by both positions' errors, and by the
// reference's orientation error times the distance between them. The
// tolerance for a comparison is a multiple of the error that noise makes
// there, widened by the spread of the demonstrated relations (how far a
// demonstrated variation is from its nearest other one: a new variation
// falls between them), counted as at most the noise's own error. Within the inner edge a relation
// earns full credit, beyond the outer edge none, and linearly less in between, so an object a
// little off lowers a confidence a little instead of leaving its slot empty.

#include "core/relation_merge.h"
#include "core/scene_model.h"

namespace sightline::core {

struct ToleranceBand {
  double inner = 0.0;
  double outer = 0.0;

  // 1 within the inner edge, 0 beyond the outer, linear in between.
  double Credit(double deviation) const {
    if (deviation <= inner) return 1.0;
    if (deviation >= outer) return 0.0;
    return (outer - deviation) / (outer - inner);
  }
};

class Tolerances {
 public:
  // Not `graded`: the outer edges are the inner ones, and unless fixed by
  // `parameters` the tolerances are learning's fixed judge (tolerance.cc).
  explicit Tolerances(const RecognitionParameters& parameters, bool graded = true);

  // Metres, for two objects `distance` metres apart whose demonstrated
  // relations spread by `spread` metres, the reference's orientation known
  // to `frame_share` of one object's error.
  ToleranceBand Position(double distance, double spread, double frame_share = 1.0) const;
  // Whether the orientation error moves a member `distance` metres away
  // more than the position errors do.
  bool OrientationMatters(double distance) const;
  // Radians, for relations whose orientations spread by `spread` radians.
  ToleranceBand Angle(double spread) const;

 private:
  double position_sigma_ = 0.0;  // metres
  double angle_sigma_ = 0.0;     // radians
  double fixed_radius_ = 0.0;    // metres, 0 when derived
  double fixed_angle_ = 0.0;     // radians, 0 when derived
  bool graded_ = true;
};

// How a member's `count` demonstrated relations merge (relation_merge.h):
// copies within a small share of the inner edges, at no distance and no
// spread, of learning's judge are dropped, whose in-or-out verdicts must
// not depend on which copy was kept. Served, a member with more relations
// than a demonstration of distinct arrangements gives (a continuous
// recording) merges its clouds of copies into means within half the inner
// edges of graded recognition with `parameters` instead, so a merged
// relation still gives the ones it stands for full credit.
RelationMerge RelationMergeRadius(const RecognitionParameters& parameters, bool judging,
                                  size_t count);

}  // namespace sightline::core
