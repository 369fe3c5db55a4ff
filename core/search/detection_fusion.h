#pragma once
// The objects a search has found so far, merged from the detections of
// every view (search.md §5.5, simplified): a detection of an object already
// known within a small distance and angle is the same object seen again and
// refines its pose; elsewhere it is a new object, or, with the id of a known
// one, that object seen where it really is.

#include <vector>

#include "core/scene_object.h"

namespace sightline::core {

struct FusionOptions {
  double max_distance = 0.05;   // metres
  double max_angle_deg = 15.0;  // what the type's symmetry leaves observable
  SymmetryTable symmetries;
};

struct FusionResult {
  int new_objects = 0;  // detections that were not already known
  int refined = 0;      // detections of a known object at its place
  int moved = 0;        // detections of a known id somewhere else
};

// Merges `detections` into `known` (in place). A refined pose is the
// confidence-weighted mean of the two; a known id seen elsewhere takes the
// new pose (the robot sees it there now). Detections without id match the
// nearest known object of their type within the bounds.
FusionResult FuseDetections(std::vector<ObjectObservation>& known,
                            const std::vector<ObjectObservation>& detections,
                            const FusionOptions& options = {});

}  // namespace sightline::core
