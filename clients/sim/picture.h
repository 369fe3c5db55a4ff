#pragma once
// The top-down SVG picture of an episode: the map (free, too close to an
// obstacle, occupied, unknown), the furniture boxes, the robot's way, every
// view as its numbered frustum footprint, the objects (found green, missing
// red) and the last step's predicted poses.

#include <string>
#include <vector>

#include "clients/sim/episode.h"

namespace sightline::sim {

struct PictureOptions {
  double pixels_per_metre = 160;
  std::string title;
};

std::string RenderPicture(const Episode& episode, const std::vector<v1::PredictedPose>& predictions,
                          const PictureOptions& options = {});

}  // namespace sightline::sim
