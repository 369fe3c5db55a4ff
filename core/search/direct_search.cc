#include "core/search/direct_search.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/next_best_view/view_rater.h"

namespace sightline::core {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The standable positions on a grid of half the spacing: where the base may
// be, coarsely enough to test every place against all of them.
std::vector<Eigen::Vector2d> StandableSamples(const OccupancyMap& map,
                                              const DirectSearchOptions& options) {
  std::vector<Eigen::Vector2d> samples;
  const double step = options.spacing / 2;
  const int cells = std::max(1, static_cast<int>(std::lround(step / map.resolution())));
  for (int row = cells / 2; row < map.height(); row += cells)
    for (int col = cells / 2; col < map.width(); col += cells) {
      const Eigen::Vector2d p = map.CellCentre(col, row);
      if (map.Standable(p, options.clearance)) samples.push_back(p);
    }
  return samples;
}

// The horizontal directions (of options.directions) from which a place can
// be seen at all: a standable sample within reach lies within the cover
// angle of the direction. Against a wall that is the room's side only.
std::vector<int> OpenDirections(const Eigen::Vector2d& place,
                                const std::vector<Eigen::Vector2d>& standable,
                                const DirectSearchOptions& options) {
  const double cos_cover = std::cos(options.cover_angle_deg * kPi / 180.0);
  std::vector<int> open;
  for (int k = 0; k < options.directions; ++k) {
    const double azimuth = 2 * kPi * k / options.directions;
    const Eigen::Vector2d d(std::cos(azimuth), std::sin(azimuth));
    const bool seen =
        std::any_of(standable.begin(), standable.end(), [&](const Eigen::Vector2d& s) {
          const Eigen::Vector2d offset = s - place;
          const double distance = offset.norm();
          return distance <= options.reach && distance > 0 && d.dot(offset) >= cos_cover * distance;
        });
    if (seen) open.push_back(k);
  }
  return open;
}

// One hypothesis per open direction at `position`, facing up towards the
// camera's nominal height.
void AddPlace(const Eigen::Vector3d& position, const std::vector<int>& directions,
              const DirectSearchOptions& options, std::vector<DirectHypothesis>& out) {
  const double elevation = std::atan2(options.view_height - position.z(), options.view_distance);
  for (const int k : directions) {
    const double azimuth = 2 * kPi * k / options.directions;
    out.push_back({position,
                   Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                   std::cos(elevation) * std::sin(azimuth), std::sin(elevation)),
                   0});
  }
}

// Points on a box's top at the spacing, at least one per axis, centred.
std::vector<Eigen::Vector3d> TopPlaces(const SupportBox& box, const DirectSearchOptions& options) {
  const int nx = std::max(1, static_cast<int>(std::floor(box.size.x() / options.spacing)));
  const int ny = std::max(1, static_cast<int>(std::floor(box.size.y() / options.spacing)));
  const Eigen::Rotation2Dd yaw(box.yaw);
  std::vector<Eigen::Vector3d> places;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const Eigen::Vector2d local((i + 0.5) * box.size.x() / nx - box.size.x() / 2,
                                  (j + 0.5) * box.size.y() / ny - box.size.y() / 2);
      const Eigen::Vector2d xy = box.centre.head<2>() + yaw * local;
      places.emplace_back(xy.x(), xy.y(),
                          box.centre.z() + box.size.z() / 2 + options.above_surface);
    }
  return places;
}

// Per bin of spacing × spacing map cells with an occupied cell (or an
// unknown one within unknown_depth of an occupied one), that cell nearest
// the bin's centre, occupied ones first.
std::vector<Eigen::Vector2d> OccupiedPlaces(const OccupancyMap& map,
                                            const DirectSearchOptions& options) {
  const int bin = std::max(1, static_cast<int>(std::lround(options.spacing / map.resolution())));
  std::vector<Eigen::Vector2d> places;
  for (int row0 = 0; row0 < map.height(); row0 += bin)
    for (int col0 = 0; col0 < map.width(); col0 += bin) {
      const double centre_col = col0 + (bin - 1) / 2.0, centre_row = row0 + (bin - 1) / 2.0;
      double best = -1;
      bool best_occupied = false;
      Eigen::Vector2d place;
      for (int row = row0; row < std::min(row0 + bin, map.height()); ++row)
        for (int col = col0; col < std::min(col0 + bin, map.width()); ++col) {
          const bool occupied = map.Occupied(col, row);
          if (!occupied && !(map.Unknown(col, row) && map.ObstacleDistance(map.CellCentre(
                                                          col, row)) <= options.unknown_depth))
            continue;
          if (best_occupied && !occupied) continue;
          const double d = std::hypot(col - centre_col, row - centre_row);
          if (best < 0 || d < best || (occupied && !best_occupied)) {
            best = d;
            best_occupied = occupied;
            place = map.CellCentre(col, row);
          }
        }
      if (best >= 0) places.push_back(place);
    }
  return places;
}

}  // namespace

std::vector<DirectHypothesis> DirectHypotheses(const OccupancyMap& map,
                                               const std::vector<SupportBox>& furniture,
                                               const DirectSearchOptions& options) {
  const std::vector<Eigen::Vector2d> standable = StandableSamples(map, options);
  std::vector<DirectHypothesis> hypotheses;
  if (!furniture.empty()) {
    for (const SupportBox& box : furniture)
      for (const Eigen::Vector3d& place : TopPlaces(box, options))
        AddPlace(place, OpenDirections(place.head<2>(), standable, options), options, hypotheses);
    return hypotheses;
  }
  for (const Eigen::Vector2d& xy : OccupiedPlaces(map, options)) {
    const std::vector<int> open = OpenDirections(xy, standable, options);
    if (open.empty()) continue;
    for (int i = 0; options.min_height + i * options.height_step <= options.max_height + 1e-9; ++i)
      AddPlace(Eigen::Vector3d(xy.x(), xy.y(), options.min_height + i * options.height_step), open,
               options, hypotheses);
  }
  return hypotheses;
}

void MarkReachable(std::vector<DirectHypothesis>& hypotheses, const OccupancyMap& map,
                   const CameraModel& camera, const DirectSearchOptions& options) {
  const std::vector<Eigen::Vector2d> standable = StandableSamples(map, options);
  const nbv_internal::Frustum frustum = nbv_internal::Frustum::Of(camera, kDirectSearchType);
  const double cos_cover = std::cos(options.cover_angle_deg * kPi / 180.0);
  for (DirectHypothesis& h : hypotheses) {
    h.reachable =
        h.covered() ||
        std::any_of(standable.begin(), standable.end(), [&](const Eigen::Vector2d& s) {
          if ((s - h.position.head<2>()).norm() > options.reach) return false;
          const Eigen::Vector3d camera_position(s.x(), s.y(), options.view_height);
          const Eigen::Vector3d to_place = h.position - camera_position;
          const double distance = to_place.norm();
          if (!(distance > 0) || -h.facing.dot(to_place) <= cos_cover * distance) return false;
          // Looking at it, or as near as the tilt limits allow (the
          // frustum may still hold it below or above the axis).
          const double tilt =
              std::clamp(std::asin(to_place.z() / distance), options.tilt_min, options.tilt_max);
          Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
          T_world_camera.translation() = camera_position;
          T_world_camera.linear() =
              (Eigen::AngleAxisd(std::atan2(to_place.y(), to_place.x()), Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitY()))
                  .toRotationMatrix();
          return frustum.Sees(T_world_camera, h.position);
        });
  }
}

int CoverHypotheses(std::vector<DirectHypothesis>& hypotheses,
                    const Eigen::Isometry3d& T_world_camera, const CameraModel& camera,
                    const DirectSearchOptions& options, int view) {
  // The next-best-view rating values a hypothesis exactly when this holds
  // (orientation utility above 0), so a view planned on one covers it.
  const double cos_cover = std::cos(options.cover_angle_deg * kPi / 180.0);
  const Eigen::Vector3d camera_position = T_world_camera.translation();
  const nbv_internal::Frustum frustum = nbv_internal::Frustum::Of(camera, kDirectSearchType);
  int covered = 0;
  for (DirectHypothesis& h : hypotheses) {
    if (h.covered()) continue;
    const Eigen::Vector3d to_camera = camera_position - h.position;
    const double distance = to_camera.norm();
    if (!(distance > 0) || h.facing.dot(to_camera) <= cos_cover * distance) continue;
    if (!frustum.Sees(T_world_camera, h.position)) continue;
    h.covered_by = view;
    ++covered;
  }
  return covered;
}

std::vector<PredictedPose> UncoveredPoses(const std::vector<DirectHypothesis>& hypotheses) {
  std::vector<PredictedPose> poses;
  for (const DirectHypothesis& h : hypotheses) {
    if (h.covered()) continue;
    Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
    T_world_object.translation() = h.position;
    T_world_object.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), h.facing).toRotationMatrix();
    poses.push_back({kDirectSearchType, "", T_world_object, 1.0, -1});
  }
  return poses;
}

NormalTable DirectSearchNormals() { return {{kDirectSearchType, {Eigen::Vector3d::UnitX()}}}; }

NbvOptions DirectSearchNbvOptions(NbvOptions base, const DirectSearchOptions& options) {
  base.normal_angle_deg = options.cover_angle_deg;
  base.min_utility = 0.001;
  return base;
}

double DirectSearchRadius(const CameraModel& camera, const std::vector<std::string>& types) {
  double largest = 0;
  for (const std::string& type : types) largest = std::max(largest, camera.RadiusFor(type));
  const double middle = (camera.limits.near + camera.limits.far) / 2;
  const double narrower = std::min(camera.fov_x_deg, camera.fov_y_deg) * kPi / 360.0;
  return std::min(largest, middle * std::sin(narrower));
}

DirectSearchProgress Progress(const std::vector<DirectHypothesis>& hypotheses) {
  DirectSearchProgress progress;
  // Hypotheses of one place are adjacent (DirectHypotheses' order), but a
  // caller may have filtered them: group by position.
  std::map<std::tuple<double, double, double>, bool> seen;
  for (const DirectHypothesis& h : hypotheses) {
    if (!h.reachable && !h.covered()) {
      ++progress.unreachable;
      continue;
    }
    progress.covered += h.covered() ? 1 : 0;
    bool& place = seen[{h.position.x(), h.position.y(), h.position.z()}];
    place = place || h.covered();
  }
  progress.hypotheses = static_cast<int>(hypotheses.size()) - progress.unreachable;
  progress.places = static_cast<int>(seen.size());
  for (const auto& place : seen) progress.places_seen += place.second ? 1 : 0;
  return progress;
}

}  // namespace sightline::core
