#pragma once
// Demonstrated relations that a recognizer cannot tell apart, kept once.
//
// A demonstration recorded continuously holds each arrangement for many
// frames, each under the detector's noise: thousands of relations that lie
// within a fraction of the tolerance of one another. Each would cost a vote
// and a comparison, and together their noise widens what is accepted by the
// tolerance once more. They are merged into means instead.

#include <Eigen/Geometry>
#include <vector>

#include "core/scene_object.h"

namespace sightline::core {

struct RelationMerge {
  double distance = 0.0;  // metres
  double angle = 0.0;     // radians
  // False, for a few relations: a relation is dropped where one kept before
  // it differs by less than `distance` in each coordinate and sin(`angle`)
  // in each element of the rotation (quadratic in the relations). True, for
  // a recording's clouds of noisy copies: each cloud is kept once, near its
  // mean; every given relation is then within `distance` metres and `angle`
  // radians of a kept one (the angle of what `compare` makes observable:
  // none for a sphere, the axis for an axial object), and for an asymmetric
  // object so is the reference as seen from the object, where its votes
  // land: a turn moves that by the object's distance times the angle
  // (linear in the relations: a grid of cells).
  bool means = false;
};

// The relations that stand for `relations` (see RelationMerge).
std::vector<Eigen::Isometry3d> MergeRelations(const std::vector<Eigen::Isometry3d>& relations,
                                              const RelationMerge& merge,
                                              const ObjectSymmetry& compare);

}  // namespace sightline::core
