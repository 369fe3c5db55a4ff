#include "convert/occupancy_map_conversion.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace sightline::convert {

core::OccupancyMap ToCore(const v1::OccupancyMap& map) {
  const v1::Quaternion& q = map.origin().orientation();
  const double yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                                1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  const std::string& bytes = map.cells();
  std::vector<std::uint8_t> cells(bytes.begin(), bytes.end());
  return core::OccupancyMap(
      map.width(), map.height(), map.resolution(),
      Eigen::Vector2d(map.origin().position().x(), map.origin().position().y()), yaw,
      std::move(cells));
}

}  // namespace sightline::convert
