#include "formats/occupancy_map_file.h"

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "formats/json_node.h"

namespace sightline::formats {
namespace {

using internal::JsonNode;

constexpr long long kMaxSide = 10000;
constexpr long long kMaxCells = 25'000'000;

long long Integer(const JsonNode& node, long long min, long long max) {
  const nlohmann::json& value = node.value();
  if (!value.is_number_integer()) {
    if (value.is_number_float()) {
      const double number = value.get<double>();
      if (std::floor(number) != number) node.Fail("expected an integer, got " + value.dump());
    } else {
      node.Number();  // throws "expected a number, got ..."
    }
  }
  const double as_double = value.get<double>();
  if (as_double < static_cast<double>(min) || as_double > static_cast<double>(max)) {
    node.Fail("expected an integer in " + std::to_string(min) + ".." + std::to_string(max) +
              ", got " + value.dump());
  }
  return static_cast<long long>(as_double);
}

// A cell value: -1 (unknown, stored as 255) or 0..100.
std::uint8_t CellValue(const JsonNode& node) {
  const nlohmann::json& value = node.value();
  // Fast paths for large maps. Non-negative integers are stored unsigned; read
  // as long long, 2^64 - 1 would pass for -1.
  if (value.is_number_unsigned()) {
    const std::uint64_t v = value.get<std::uint64_t>();
    if (v <= 100) return static_cast<std::uint8_t>(v);
  } else if (value.is_number_integer() && value.get<long long>() == -1) {
    return 255;
  }
  const long long v = Integer(node, -1, 100);
  return v < 0 ? 255 : static_cast<std::uint8_t>(v);
}

}  // namespace

v1::OccupancyMap ParseOccupancyMapJson(std::string_view text) {
  const nlohmann::json document = internal::ParseJsonText(text);
  const JsonNode root = JsonNode::Root(document);
  if (!document.is_object()) root.Fail("expected an object");
  const long long width = Integer(root.Field("width"), 1, kMaxSide);
  const long long height = Integer(root.Field("height"), 1, kMaxSide);
  if (width * height > kMaxCells) {
    root.Field("height").Fail("width * height = " + std::to_string(width * height) + " exceeds " +
                              std::to_string(kMaxCells) + " cells");
  }
  const JsonNode resolution_node = root.Field("resolution");
  const double resolution = resolution_node.Number();
  if (!(resolution > 0.0 && resolution <= 10.0)) {
    resolution_node.Fail("expected a resolution in (0, 10] metres, got " +
                         resolution_node.value().dump());
  }
  const JsonNode origin_node = root.Field("origin");
  const auto origin = origin_node.Numbers<3>();
  for (double v : origin) {
    if (!std::isfinite(v)) origin_node.Fail("expected finite numbers");
  }

  const std::size_t cell_count = static_cast<std::size_t>(width * height);
  std::string cells;
  const auto rle = root.OptionalField("data_rle");
  const auto data = root.OptionalField("data");
  if (rle && data) root.Fail("expected either data_rle or data, not both");
  if (rle) {
    cells.reserve(cell_count);
    const std::size_t runs = rle->ArraySize();
    for (std::size_t i = 0; i < runs; ++i) {
      const JsonNode run = rle->Element(i);
      if (run.ArraySize() != 2) run.Fail("expected [value, count]");
      const std::uint8_t value = CellValue(run.Element(0));
      const long long count = Integer(run.Element(1), 0, kMaxCells);
      if (cells.size() + static_cast<std::size_t>(count) > cell_count) {
        run.Element(1).Fail("the runs exceed width * height = " + std::to_string(cell_count) +
                            " cells");
      }
      cells.append(static_cast<std::size_t>(count), static_cast<char>(value));
    }
    if (cells.size() != cell_count) {
      rle->Fail("the runs cover " + std::to_string(cells.size()) +
                " cells, expected width * height = " + std::to_string(cell_count));
    }
  } else if (data) {
    const std::size_t size = data->ArraySize();
    if (size != cell_count) {
      data->Fail("expected width * height = " + std::to_string(cell_count) + " values, got " +
                 std::to_string(size));
    }
    cells.resize(cell_count);
    for (std::size_t i = 0; i < size; ++i)
      cells[i] = static_cast<char>(CellValue(data->Element(i)));
  } else {
    root.Fail("expected the cells as data_rle or data");
  }

  v1::OccupancyMap map;
  map.set_width(static_cast<std::int32_t>(width));
  map.set_height(static_cast<std::int32_t>(height));
  map.set_resolution(resolution);
  v1::Pose& pose = *map.mutable_origin();
  pose.mutable_position()->set_x(origin[0]);
  pose.mutable_position()->set_y(origin[1]);
  pose.mutable_position()->set_z(0.0);
  pose.mutable_orientation()->set_w(std::cos(origin[2] / 2.0));
  pose.mutable_orientation()->set_x(0.0);
  pose.mutable_orientation()->set_y(0.0);
  pose.mutable_orientation()->set_z(std::sin(origin[2] / 2.0));
  map.set_cells(std::move(cells));
  return map;
}

std::string OccupancyMapJson(const v1::OccupancyMap& map) {
  nlohmann::json document;
  document["width"] = map.width();
  document["height"] = map.height();
  document["resolution"] = map.resolution();
  const v1::Quaternion& q = map.origin().orientation();
  const double yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                                1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  document["origin"] = {map.origin().position().x(), map.origin().position().y(), yaw};
  nlohmann::json runs = nlohmann::json::array();
  const std::string& cells = map.cells();
  std::size_t i = 0;
  while (i < cells.size()) {
    const auto byte = static_cast<std::uint8_t>(cells[i]);
    std::size_t j = i + 1;
    while (j < cells.size() && cells[j] == cells[i]) ++j;
    const int value = byte <= 100 ? byte : -1;
    runs.push_back({value, j - i});
    i = j;
  }
  document["data_rle"] = std::move(runs);
  return document.dump();
}

}  // namespace sightline::formats
