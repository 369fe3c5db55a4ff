#pragma once
// The occupancy map JSON format (../shared/data/env/lab_map.json): a ROS
// map_server grid as {"width", "height", "resolution", "origin": [x, y, yaw],
// and the cells either as "data_rle": [[value, count], ...] or as "data":
// [value, ...]}, row-major from the lowest row, values -1 (unknown) or
// 0..100. Other fields (image, thresholds, frame, ...) are ignored.

#include <string>
#include <string_view>

#include "formats/demonstration_file.h"  // FormatError
#include "sightline/v1/search.pb.h"

namespace sightline::formats {

// Parses and validates a map: sizes 1..10000 cells with width * height at
// most 25,000,000, resolution in (0, 10] metres, run lengths summing to
// exactly width * height, values in -1..100. Unknown (-1) becomes 255 in
// the cells. Throws FormatError naming the JSON path of the first problem.
v1::OccupancyMap ParseOccupancyMapJson(std::string_view text);

// Writes the run-length form; ParseOccupancyMapJson reads it back unchanged
// (cells other than 0..100 are written as -1).
std::string OccupancyMapJson(const v1::OccupancyMap& map);

}  // namespace sightline::formats
