#pragma once
// Geometry of rotationally symmetric objects: comparing their orientations,
// and giving them a frame that turns with the scene.
//
// The original canonicalizes a symmetric object's spin against the world
// frame, so a place setting turned on the table no longer matches its model.
// Here a symmetric *reference* takes its spin from the direction to another
// object of its ISM (the anchor), and a symmetric *member* is compared by
// position and symmetry axis only. Both are invariant under any rigid motion
// that keeps the axes' relation to the scene, in particular any translation
// plus rotation about the vertical.

#include <Eigen/Geometry>
#include <optional>

#include "core/scene_object.h"

namespace sightline::core {

// Angle in degrees between an observed and an expected orientation, ignoring
// what `symmetry` makes unobservable (spin about the axis; everything for a
// sphere).
double OrientationDeviationDeg(const Eigen::Matrix3d& R_world_observed,
                               const Eigen::Matrix3d& R_world_expected,
                               const ObjectSymmetry& symmetry);

// T_world_frame for a symmetric object at T_world_object: same position; for
// an axial object the same axis with the spin turned so that the object's
// reference direction (axis.unitOrthogonal()) points at `anchor_world`
// projected onto the plane normal to the axis; for a sphere, world Z up and
// X towards the anchor. nullopt if the anchor lies on the axis (within 1 mm).
std::optional<Eigen::Isometry3d> AnchoredFrame(const Eigen::Isometry3d& T_world_object,
                                               const ObjectSymmetry& symmetry,
                                               const Eigen::Vector3d& anchor_world);

// Turns `frame` so its symmetry axis coincides with that of `object`, keeping
// the spin, and moves it to the object's position: a frame hypothesis of a
// symmetric reference snapped onto the reference object it belongs to.
Eigen::Isometry3d SnapToObject(const Eigen::Isometry3d& frame, const Eigen::Isometry3d& object,
                               const ObjectSymmetry& symmetry);

}  // namespace sightline::core
