#pragma once
// Occupancy maps: API message -> core value. The message is assumed
// validated (sizes and cell count as formats/occupancy_map_file.h checks).

#include "core/next_best_view/occupancy_map.h"
#include "sightline/v1/search.pb.h"

namespace sightline::convert {

// The origin's yaw is taken from its quaternion (rotation about z; any
// roll/pitch is ignored), its position's x and y as the corner of cell (0, 0).
// Computes the map's obstacle distances (linear in the cell count).
core::OccupancyMap ToCore(const v1::OccupancyMap& map);

}  // namespace sightline::convert
