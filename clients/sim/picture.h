#pragma once
// The top-down SVG picture of an episode: the map (free, too close to an
// obstacle, occupied, unknown), the furniture boxes, the robot's way, every
// view as its numbered frustum footprint, the objects (found green, missing
// red), the last step's predicted poses and the direct search's hypotheses
// (per place: how many of its heights and directions were covered).

#include <string>
#include <vector>

#include "clients/sim/episode.h"
#include "core/search/direct_search.h"

namespace sightline::sim {

struct PictureOptions {
  double pixels_per_metre = 160;
  std::string title;
  std::vector<core::DirectHypothesis> hypotheses;  // none: the direct search did not run
};

std::string RenderPicture(const Episode& episode, const std::vector<v1::PredictedPose>& predictions,
                          const PictureOptions& options = {});

}  // namespace sightline::sim
