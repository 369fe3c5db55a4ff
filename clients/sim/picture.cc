#include "clients/sim/picture.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <map>
#include <sstream>
#include <utility>

namespace sightline::sim {
namespace {

const char* kFree = "#ffffff";
const char* kNearObstacle = "#e6e6e6";  // free but the base may not stand there
const char* kOccupied = "#333333";
const char* kUnknown = "#bdbdbd";

std::string Num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", v);
  return buffer;
}

std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

const char* PhaseColour(const std::string& phase) {
  if (phase == "asr") return "#e66100";
  if (phase == "direct") return "#1b9e77";
  if (phase == "demonstrated") return "#b8860b";
  return "#1f78b4";
}

// World (metres) to picture (pixels, y down) over a window of the map.
struct Frame {
  Eigen::Vector2d lo, hi;
  double scale;
  double X(double x) const { return (x - lo.x()) * scale; }
  double Y(double y) const { return (hi.y() - y) * scale; }
  std::string Point(const Eigen::Vector2d& p) const { return Num(X(p.x())) + "," + Num(Y(p.y())); }
};

const char* CellColour(const OccupancyGrid& grid, const Cell& c) {
  if (grid.Value(c) == OccupancyGrid::kUnknown) return kUnknown;
  if (grid.Occupied(c)) return kOccupied;
  return grid.Standable(c) ? kFree : kNearObstacle;
}

// The window: every known cell, every object and view, plus a margin.
Frame MakeFrame(const Episode& episode, double scale) {
  const OccupancyGrid& grid = *episode.world().env.grid;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  auto include = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (int row = 0; row < grid.height(); ++row)
    for (int col = 0; col < grid.width(); ++col)
      if (grid.Value({col, row}) != OccupancyGrid::kUnknown) include(grid.Centre({col, row}));
  for (const WorldObject& o : episode.world().objects)
    include(o.T_world_object.translation().head<2>());
  for (const ViewRecord& v : episode.views()) include(Eigen::Vector2d(v.robot.x(), v.robot.y()));
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(0.4);
  return {lo - margin, hi + margin, scale};
}

void DrawMap(std::ostringstream& svg, const Frame& f, const OccupancyGrid& grid) {
  // One rectangle per run of equal colour in a row keeps the file small.
  const double cell = grid.resolution() * f.scale;
  svg << "<g shape-rendering=\"crispEdges\">\n";
  for (int row = 0; row < grid.height(); ++row) {
    int start = 0;
    for (int col = 1; col <= grid.width(); ++col) {
      const char* colour = CellColour(grid, {start, row});
      if (col < grid.width() && CellColour(grid, {col, row}) == colour) continue;
      if (colour != kUnknown) {
        const Eigen::Vector2d corner =
            grid.Centre({start, row}) - Eigen::Vector2d::Constant(grid.resolution() / 2);
        svg << "<rect x=\"" << Num(f.X(corner.x())) << "\" y=\"" << Num(f.Y(corner.y()) - cell)
            << "\" width=\"" << Num(cell * (col - start) + 0.5) << "\" height=\"" << Num(cell + 0.5)
            << "\" fill=\"" << colour << "\"/>\n";
      }
      start = col;
    }
  }
  svg << "</g>\n";
}

void DrawFurniture(std::ostringstream& svg, const Frame& f, const std::vector<Box>& boxes) {
  svg << "<g fill=\"#a0522d\" fill-opacity=\"0.25\" stroke=\"#a0522d\" stroke-width=\"1\">\n";
  for (const Box& box : boxes) {
    const Eigen::Rotation2Dd turn(box.yaw);
    const Eigen::Vector2d c = box.centre.head<2>(), h = box.size.head<2>() / 2;
    svg << "<polygon points=\"";
    for (const Eigen::Vector2d& corner :
         {Eigen::Vector2d(-h.x(), -h.y()), Eigen::Vector2d(h.x(), -h.y()),
          Eigen::Vector2d(h.x(), h.y()), Eigen::Vector2d(-h.x(), h.y())})
      svg << f.Point(c + turn * corner) << " ";
    svg << "\"><title>" << Escape(box.name) << "</title></polygon>\n";
  }
  svg << "</g>\n";
}

void DrawViews(std::ostringstream& svg, const Frame& f, const Episode& episode) {
  const Camera& camera = episode.world().env.camera;
  // The robot's way from view to view, and where it started.
  svg << "<g fill=\"none\" stroke=\"#555\" stroke-width=\"1\" stroke-dasharray=\"4,3\">\n";
  for (const ViewRecord& v : episode.views()) {
    if (v.path.size() < 2) continue;
    svg << "<polyline points=\"";
    for (const Eigen::Vector2d& p : v.path) svg << f.Point(p) << " ";
    svg << "\"/>\n";
  }
  svg << "</g>\n";
  if (!episode.views().empty()) {
    const v1::RobotState& s = episode.views()[0].from;
    svg << "<rect x=\"" << Num(f.X(s.x()) - 4) << "\" y=\"" << Num(f.Y(s.y()) - 4)
        << "\" width=\"8\" height=\"8\" fill=\"#000\"><title>start</title></rect>\n";
  }
  for (const ViewRecord& v : episode.views()) {
    // The frustum's horizontal footprint: apex at the camera, out to the
    // far plane along the (tilted) axis.
    const Eigen::Vector3d axis = v.T_world_camera.linear() * Eigen::Vector3d::UnitX();
    const double heading = std::atan2(axis.y(), axis.x());
    const double reach = camera.far * std::hypot(axis.x(), axis.y());
    const double half = Radians(camera.fov_x_deg) / 2;
    const Eigen::Vector2d apex = v.T_world_camera.translation().head<2>();
    const Eigen::Vector2d left =
        apex + reach / std::cos(half) *
                   Eigen::Vector2d(std::cos(heading + half), std::sin(heading + half));
    const Eigen::Vector2d right =
        apex + reach / std::cos(half) *
                   Eigen::Vector2d(std::cos(heading - half), std::sin(heading - half));
    const char* colour = PhaseColour(v.phase);
    const bool saw = !v.detections.empty();
    svg << "<polygon points=\"" << f.Point(apex) << " " << f.Point(left) << " " << f.Point(right)
        << "\" fill=\"" << colour << "\" fill-opacity=\"" << (saw ? "0.28" : "0.08")
        << "\" stroke=\"" << colour << "\" stroke-opacity=\"0.7\" stroke-width=\""
        << (saw ? "1.5" : "0.6") << "\"" << (v.reachable ? "" : " stroke-dasharray=\"2,2\"")
        << "><title>view " << v.index << " (" << v.phase << "), " << v.detections.size()
        << " detections"
        << (v.planned ? ", planned on " + std::to_string(v.planned->covered_poses) + " poses" : "")
        << "</title></polygon>\n";
    const Eigen::Vector2d label =
        apex + 0.3 * reach * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    svg << "<text x=\"" << Num(f.X(label.x())) << "\" y=\"" << Num(f.Y(label.y()) + 3)
        << "\" font-size=\"9\" text-anchor=\"middle\" fill=\"" << colour
        << "\" font-weight=\"bold\" stroke=\"#fff\" stroke-width=\"2\" paint-order=\"stroke\">"
        << v.index << "</text>\n";
  }
}

// One dot per place of the direct search (its heights and directions
// together): hollow grey while nothing there was covered, filled in the
// direct views' colour as its share covered grows.
void DrawHypotheses(std::ostringstream& svg, const Frame& f,
                    const std::vector<core::DirectHypothesis>& hypotheses) {
  struct Place {
    int total = 0;
    int covered = 0;
    int first_view = 0;
  };
  std::map<std::pair<double, double>, Place> places;
  for (const core::DirectHypothesis& h : hypotheses) {
    Place& place = places[{h.position.x(), h.position.y()}];
    ++place.total;
    if (!h.covered()) continue;
    ++place.covered;
    if (place.first_view == 0 || h.covered_by < place.first_view) place.first_view = h.covered_by;
  }
  svg << "<g stroke-width=\"0.8\">\n";
  for (const auto& [xy, place] : places) {
    const double share = static_cast<double>(place.covered) / place.total;
    svg << "<circle cx=\"" << Num(f.X(xy.first)) << "\" cy=\"" << Num(f.Y(xy.second))
        << "\" r=\"2.5\" fill=\"#1b9e77\" fill-opacity=\"" << Num(share) << "\" stroke=\""
        << (place.covered == 0 ? "#888" : "#1b9e77") << "\"><title>direct-search place ("
        << Num(xy.first) << ", " << Num(xy.second) << "): " << place.covered << " of "
        << place.total << " heights × directions covered";
    if (place.first_view > 0) svg << ", first by view " << place.first_view;
    svg << "</title></circle>\n";
  }
  svg << "</g>\n";
}

void DrawObjects(std::ostringstream& svg, const Frame& f, const Episode& episode,
                 const std::vector<v1::PredictedPose>& predictions) {
  svg << "<g fill=\"#c51b7d\" fill-opacity=\"0.45\">\n";
  for (const v1::PredictedPose& p : predictions)
    svg << "<circle cx=\"" << Num(f.X(p.pose().position().x())) << "\" cy=\""
        << Num(f.Y(p.pose().position().y())) << "\" r=\"1.5\"/>\n";
  svg << "</g>\n";
  int i = 0;
  for (const WorldObject& o : episode.world().objects) {
    const bool found = episode.IsFound(o.type, o.id);
    const Eigen::Vector2d p = o.T_world_object.translation().head<2>();
    svg << "<circle cx=\"" << Num(f.X(p.x())) << "\" cy=\"" << Num(f.Y(p.y()))
        << "\" r=\"4\" fill=\"" << (found ? "#1a9641" : "#d7191c")
        << "\" stroke=\"#000\" stroke-width=\"0.6\"><title>" << Escape(o.type + " " + o.id)
        << (found ? " (found)" : " (missing)") << "</title></circle>\n";
    // Labels alternate sides so neighbours on a table stay readable.
    const bool right = (i++ % 2) == 0;
    svg << "<text x=\"" << Num(f.X(p.x()) + (right ? 6 : -6)) << "\" y=\"" << Num(f.Y(p.y()) + 3)
        << "\" font-size=\"9\" text-anchor=\"" << (right ? "start" : "end")
        << "\" fill=\"#000\" stroke=\"#fff\" stroke-width=\"2.5\" paint-order=\"stroke\">"
        << Escape(o.type) << "</text>\n";
  }
}

void DrawLegend(std::ostringstream& svg, double y, const std::string& title) {
  svg << "<g font-size=\"11\" font-family=\"sans-serif\">\n";
  svg << "<text x=\"8\" y=\"" << Num(y + 14) << "\" font-weight=\"bold\">" << Escape(title)
      << "</text>\n";
  struct Item {
    const char* colour;
    const char* text;
    bool dot;
  };
  const Item items[] = {
      {"#1f78b4", "coverage view", false},
      {"#1b9e77", "direct-search view (also asr's, no prediction worth one)", false},
      {"#e66100", "server's next-best view", false},
      {"#b8860b", "server's view of a demonstrated place", false},
      {"#1a9641", "object found", true},
      {"#d7191c", "object missing", true},
      {"#c51b7d", "predicted pose (last step)", true},
      {"#1b9e77", "direct-search place (filled: share covered)", true},
      {kNearObstacle, "too close to obstacles", false}};
  // Rows as wide as the narrowest picture (900 px); the kinds of view first.
  double x = 8, row = y;
  for (const Item& item : items) {
    const double item_width = 14 + 6.2 * static_cast<double>(std::string(item.text).size()) + 14;
    if (x + item_width > 900) {
      x = 8;
      row += 16;
    }
    if (item.dot)
      svg << "<circle cx=\"" << Num(x + 5) << "\" cy=\"" << Num(row + 30) << "\" r=\"4\" fill=\""
          << item.colour << "\"/>\n";
    else
      svg << "<rect x=\"" << Num(x) << "\" y=\"" << Num(row + 25)
          << "\" width=\"10\" height=\"10\" fill=\"" << item.colour
          << "\" stroke=\"#777\" stroke-width=\"0.5\"/>\n";
    svg << "<text x=\"" << Num(x + 14) << "\" y=\"" << Num(row + 34) << "\">" << item.text
        << "</text>\n";
    x += item_width;
  }
  svg << "</g>\n";
}

}  // namespace

std::string RenderPicture(const Episode& episode, const std::vector<v1::PredictedPose>& predictions,
                          const PictureOptions& options) {
  const Frame f = MakeFrame(episode, options.pixels_per_metre);
  const double width = std::max(f.X(f.hi.x()), 900.0), height = f.Y(f.lo.y());
  const double legend = 80;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Num(width) << "\" height=\""
      << Num(height + legend) << "\" viewBox=\"0 0 " << Num(width) << " " << Num(height + legend)
      << "\" font-family=\"sans-serif\">\n";
  svg << "<rect width=\"100%\" height=\"100%\" fill=\"" << kUnknown << "\"/>\n";
  DrawMap(svg, f, *episode.world().env.grid);
  DrawFurniture(svg, f, episode.world().env.furniture);
  DrawHypotheses(svg, f, options.hypotheses);
  DrawViews(svg, f, episode);
  DrawObjects(svg, f, episode, predictions);
  svg << "<rect x=\"0\" y=\"" << Num(height) << "\" width=\"" << Num(width) << "\" height=\""
      << legend << "\" fill=\"#fff\"/>\n";
  DrawLegend(svg, height, options.title);
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace sightline::sim
