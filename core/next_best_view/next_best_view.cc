#include "core/next_best_view/next_best_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>

#include "core/next_best_view/hex_grid.h"
#include "core/next_best_view/sphere_samples.h"
#include "core/next_best_view/view_rater.h"
#include "core/parallel_for.h"

namespace sightline::core {
namespace {

using nbv_internal::CosineFalloff;
using nbv_internal::Frustum;
using nbv_internal::kPi;
using nbv_internal::MotionCosts;

double Radians(double degrees) { return degrees * kPi / 180.0; }

// One object type present among the active predictions.
struct TypeInfo {
  std::string name;
  DetectionLimits limits;
  Frustum frustum;
  double seconds;
};

// An active prediction, flattened for the hot loop. Predictions that are
// the same pose (one demonstrated relation drawn many times) are one point
// counted `weight` times: each adds the same utility to every view.
struct ActivePoint {
  Eigen::Vector3d p;
  int type;
  const std::vector<Eigen::Vector3d>* normals;
  bool omnidirectional;
  double weight;
};

// The bytes that make two active predictions the same point to every view:
// type, position and the normals still active.
std::string PointKey(int type, const PredictionCloud::Point& point) {
  std::string key(reinterpret_cast<const char*>(&type), sizeof type);
  const Eigen::Vector3d p = point.pose.T_world_object.translation();
  key.append(reinterpret_cast<const char*>(p.data()), 3 * sizeof(double));
  for (const Eigen::Vector3d& n : point.normals)
    key.append(reinterpret_cast<const char*>(n.data()), 3 * sizeof(double));
  return key;
}

struct Orientation {
  Eigen::Vector3d axis;
  Eigen::Matrix3d R_world_camera;
  double heading;
  double tilt;
};

// acos(c), with a short series for the small angles the side utility sees
// (below 20 deg: acos c = 2 asin s, s = sqrt((1 - c) / 2) <= 0.174, the
// series to s^11 is exact to 1e-13).
inline double AngleFromCosine(double c) {
  if (c >= 1.0) return 0.0;
  const double s2 = 0.5 * (1.0 - c);
  if (s2 > 0.0302) return std::acos(c);  // s > 0.174
  const double s = std::sqrt(s2);
  // asin s = s (1 + s^2/6 + 3 s^4/40 + 5 s^6/112 + 35 s^8/1152 + 63 s^10/2816)
  double p = 63.0 / 2816.0;
  p = p * s2 + 35.0 / 1152.0;
  p = p * s2 + 5.0 / 112.0;
  p = p * s2 + 3.0 / 40.0;
  p = p * s2 + 1.0 / 6.0;
  p = p * s2 + 1.0;
  return 2.0 * s * p;
}

// What a point at `offset` from the camera (distance `distance`, direction
// `direction` = offset / distance) is worth to a camera looking along
// `axis`, before its orientation utility: u_side * u_prox if it is inside
// the frustum, else 0 (search.md §2.4). Shared by the search and RateView.
inline double PositionalUtility(const Eigen::Vector3d& offset, double distance,
                                const Eigen::Vector3d& direction, const Orientation& orientation,
                                const TypeInfo& type, double side_threshold, double cos_side) {
  const double cos_angle = orientation.axis.dot(direction);
  if (!(cos_angle > cos_side)) return 0.0;
  // Cheapest rejections first: depth, then the lens frusta, then the trigonometry.
  const double depth = distance * cos_angle;
  if (!(depth > type.limits.near && depth < type.limits.far)) return 0.0;
  if (!type.frustum.Contains(orientation.R_world_camera.transpose() * offset)) return 0.0;
  const double proximity = nbv_internal::ProximityUtility(depth, type.limits);
  if (proximity <= 0.0) return 0.0;
  return CosineFalloff(AngleFromCosine(cos_angle), side_threshold) * proximity;
}

double OrientationUtilityOf(const ActivePoint& point, const Eigen::Vector3d& direction,
                            double normal_threshold) {
  return nbv_internal::OrientationUtility(*point.normals, point.omnidirectional, -direction,
                                          normal_threshold);
}

// Viewing directions bucketed on a cube map, so a point's direction finds
// the few sampled axes within the side-utility cone without trying all.
class DirectionIndex {
 public:
  DirectionIndex(const std::vector<Orientation>& orientations, double cone) {
    buckets_.resize(6 * kBins * kBins);
    for (int face = 0; face < 6; ++face) {
      for (int iu = 0; iu < kBins; ++iu) {
        for (int iv = 0; iv < kBins; ++iv) {
          const Eigen::Vector3d centre = FacePoint(face, iu + 0.5, iv + 0.5).normalized();
          double radius = 0.0;
          for (int corner = 0; corner < 4; ++corner) {
            const Eigen::Vector3d c =
                FacePoint(face, iu + (corner & 1), iv + (corner >> 1)).normalized();
            radius = std::max(radius, std::acos(std::clamp(centre.dot(c), -1.0, 1.0)));
          }
          const double cos_reach = std::cos(std::min(cone + radius + 1e-6, kPi));
          std::vector<int>& bucket =
              buckets_[static_cast<std::size_t>((face * kBins + iu) * kBins + iv)];
          for (std::size_t k = 0; k < orientations.size(); ++k) {
            if (orientations[k].axis.dot(centre) >= cos_reach)
              bucket.push_back(static_cast<int>(k));
          }
        }
      }
    }
  }

  const std::vector<int>& Near(const Eigen::Vector3d& d) const {
    const std::array<double, 3> a = {std::abs(d.x()), std::abs(d.y()), std::abs(d.z())};
    int axis = 0;
    if (a[1] > a[axis]) axis = 1;
    if (a[2] > a[axis]) axis = 2;
    const int face = 2 * axis + (d[axis] < 0.0 ? 1 : 0);
    const int u_axis = (axis + 1) % 3;
    const int v_axis = (axis + 2) % 3;
    const double scale = 1.0 / a[static_cast<std::size_t>(axis)];
    const int iu = Cell(d[u_axis] * scale);
    const int iv = Cell(d[v_axis] * scale);
    return buckets_[static_cast<std::size_t>((face * kBins + iu) * kBins + iv)];
  }

 private:
  static constexpr int kBins = 16;

  static int Cell(double t) {  // t in [-1, 1]
    return std::clamp(static_cast<int>(std::floor((t + 1.0) * 0.5 * kBins)), 0, kBins - 1);
  }

  // The point of face `face` at bin coordinates (u, v) in [0, kBins].
  static Eigen::Vector3d FacePoint(int face, double u, double v) {
    const int axis = face / 2;
    Eigen::Vector3d p;
    p[axis] = (face % 2 == 0) ? 1.0 : -1.0;
    p[(axis + 1) % 3] = 2.0 * u / kBins - 1.0;
    p[(axis + 2) % 3] = 2.0 * v / kBins - 1.0;
    return p;
  }

  std::vector<std::vector<int>> buckets_;
};

// The active points bucketed on an xy grid, for radius searches.
class PointGrid {
 public:
  explicit PointGrid(const std::vector<ActivePoint>& points) : points_(&points) {
    if (points.empty()) return;
    min_ = max_ = points.front().p.head<2>();
    for (const ActivePoint& point : points) {
      min_ = min_.cwiseMin(point.p.head<2>());
      max_ = max_.cwiseMax(point.p.head<2>());
    }
    const Eigen::Vector2d size = max_ - min_;
    cell_ = std::max({0.25, size.x() / 256.0, size.y() / 256.0});
    nx_ = static_cast<int>(size.x() / cell_) + 1;
    ny_ = static_cast<int>(size.y() / cell_) + 1;
    cells_.resize(static_cast<std::size_t>(nx_) * ny_);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto [ix, iy] = CellOf(points[i].p.head<2>());
      cells_[static_cast<std::size_t>(iy) * nx_ + ix].push_back(static_cast<int>(i));
    }
  }

  // Indices of the points within `radius` of `centre`, in a fixed
  // (cell-major) order; with `first_only`, stops at the first.
  std::vector<int> Within(const Eigen::Vector3d& centre, double radius, bool first_only) const {
    std::vector<int> found;
    if (cells_.empty()) return found;
    const double r2 = radius * radius;
    const int x0 =
        std::max(0, static_cast<int>(std::floor((centre.x() - radius - min_.x()) / cell_)));
    const int x1 =
        std::min(nx_ - 1, static_cast<int>(std::floor((centre.x() + radius - min_.x()) / cell_)));
    const int y0 =
        std::max(0, static_cast<int>(std::floor((centre.y() - radius - min_.y()) / cell_)));
    const int y1 =
        std::min(ny_ - 1, static_cast<int>(std::floor((centre.y() + radius - min_.y()) / cell_)));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        const Eigen::Vector2d lo = min_ + cell_ * Eigen::Vector2d(ix, iy);
        const Eigen::Vector2d nearest =
            centre.head<2>().cwiseMax(lo).cwiseMin(lo + Eigen::Vector2d::Constant(cell_));
        if ((nearest - centre.head<2>()).squaredNorm() > r2) continue;
        for (int i : cells_[static_cast<std::size_t>(iy) * nx_ + ix]) {
          if (((*points_)[static_cast<std::size_t>(i)].p - centre).squaredNorm() <= r2) {
            found.push_back(i);
            if (first_only) return found;
          }
        }
      }
    }
    return found;
  }

 private:
  std::pair<int, int> CellOf(const Eigen::Vector2d& p) const {
    const int ix = std::clamp(static_cast<int>((p.x() - min_.x()) / cell_), 0, nx_ - 1);
    const int iy = std::clamp(static_cast<int>((p.y() - min_.y()) / cell_), 0, ny_ - 1);
    return {ix, iy};
  }

  const std::vector<ActivePoint>* points_;
  Eigen::Vector2d min_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_ = Eigen::Vector2d::Zero();
  double cell_ = 1.0;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<std::vector<int>> cells_;
};

// A rated candidate: a reachable, standable view with some utility.
struct Candidate {
  RobotState state;
  MotionCosts motion;
};

struct PositionResult {
  std::vector<Candidate> candidates;
  std::vector<double> type_utility;  // candidates.size() x type count
};

// Everything one NextBestView / RateView call derives from its inputs once.
class Context {
 public:
  Context(const NbvProblem& problem, const NbvOptions& options) {
    const CameraModel& camera = problem.camera;
    std::map<std::string, int> type_index;
    for (const std::string& name : problem.cloud->ActiveTypes()) {
      type_index[name] = static_cast<int>(types_.size());
      types_.push_back({name, camera.LimitsFor(name), Frustum::Of(camera, name),
                        camera.RecognitionSeconds(name)});
      total_seconds_ += types_.back().seconds;
    }
    std::unordered_map<std::string, std::size_t> seen;
    for (const PredictionCloud::Point& point : problem.cloud->points()) {
      if (!point.active) continue;
      const int type = type_index.at(point.pose.type);
      const auto [it, added] = seen.try_emplace(PointKey(type, point), points_.size());
      if (!added) {
        points_[it->second].weight += 1.0;
        continue;
      }
      points_.push_back({point.pose.T_world_object.translation(), type, &point.normals,
                         point.omnidirectional, 1.0});
    }
    side_threshold_ = nbv_internal::SideThreshold(camera);
    cos_side_ = std::cos(side_threshold_);
    normal_threshold_ = Radians(options.normal_angle_deg);
    // A point off the axis by less than the side threshold and with depth
    // below the far limit is at most far / cos(side) from the camera.
    double far = 0.0;
    for (const TypeInfo& type : types_) far = std::max(far, type.limits.far);
    double lens_reach = 0.0;
    for (const Eigen::Vector3d& lens : camera.lenses)
      lens_reach = std::max(lens_reach, lens.norm());
    search_radius_ = far / std::max(cos_side_, 1e-6) + lens_reach +
                     problem.robot.pan_tilt_to_camera.norm() + 1e-9;
  }

  const std::vector<TypeInfo>& types() const { return types_; }
  const std::vector<ActivePoint>& points() const { return points_; }
  double total_seconds() const { return total_seconds_; }
  double side_threshold() const { return side_threshold_; }
  double cos_side() const { return cos_side_; }
  double normal_threshold() const { return normal_threshold_; }
  double search_radius() const { return search_radius_; }

  // Per type, the utility of a view from camera pose T_world_camera.
  std::vector<double> TypeUtilities(const Eigen::Isometry3d& T_world_camera) const {
    std::vector<double> utility(types_.size(), 0.0);
    Orientation orientation;
    orientation.R_world_camera = T_world_camera.linear();
    orientation.axis = orientation.R_world_camera.col(0);
    const Eigen::Vector3d c = T_world_camera.translation();
    for (const ActivePoint& point : points_) {
      const Eigen::Vector3d offset = point.p - c;
      const double distance = offset.norm();
      if (!(distance > 0.0)) continue;
      const Eigen::Vector3d direction = offset / distance;
      const TypeInfo& type = types_[static_cast<std::size_t>(point.type)];
      const double positional = PositionalUtility(offset, distance, direction, orientation, type,
                                                  side_threshold_, cos_side_);
      if (positional <= 0.0) continue;
      utility[static_cast<std::size_t>(point.type)] +=
          point.weight * OrientationUtilityOf(point, direction, normal_threshold_) * positional;
    }
    return utility;
  }

 private:
  std::vector<TypeInfo> types_;
  std::vector<ActivePoint> points_;
  double total_seconds_ = 0.0;
  double side_threshold_ = 0.0;
  double cos_side_ = 1.0;
  double normal_threshold_ = 0.0;
  double search_radius_ = 0.0;
};

// The searched-type subset of a candidate (search.md §2.6.4) in closed
// form: every cost but recognition is the same for all subsets and the
// rating is additive over types, so the best subset holds exactly the types
// whose normalized utility outweighs their recognition time; if none does,
// the single least bad type (a view must search something).
std::vector<int> ChooseTypes(const NbvOptions& options, const Context& context,
                             const double* type_utility, double utility_max) {
  std::vector<int> chosen;
  int least_bad = -1;
  double least_bad_gain = -std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < context.types().size(); ++t) {
    if (!(type_utility[t] > 0.0)) continue;
    const double recognition =
        context.total_seconds() > 0.0 ? context.types()[t].seconds / context.total_seconds() : 0.0;
    const double gain = options.utility_weight * type_utility[t] / utility_max -
                        options.recognition_weight * recognition;
    if (gain > 0.0) chosen.push_back(static_cast<int>(t));
    if (gain > least_bad_gain) {
      least_bad_gain = gain;
      least_bad = static_cast<int>(t);
    }
  }
  if (chosen.empty() && least_bad >= 0) chosen.push_back(least_bad);
  return chosen;
}

double RecognitionFraction(const Context& context, const std::vector<int>& types) {
  if (!(context.total_seconds() > 0.0)) return 0.0;
  double seconds = 0.0;
  for (int t : types) seconds += context.types()[static_cast<std::size_t>(t)].seconds;
  return seconds / context.total_seconds();
}

class Search {
 public:
  Search(const NbvProblem& problem, const NbvOptions& options, const Context& context)
      : problem_(problem), options_(options), context_(context), grid_(context.points()) {
    const RobotModel& robot = problem.robot;
    std::vector<Eigen::Vector3d> axes = nbv_internal::ReachableAxes(
        nbv_internal::GoldenSphereAxes(options.orientations), robot.tilt_min, robot.tilt_max);
    // The golden sphere has few samples near the tilt limits, each at one
    // heading; the lowest shelf (or the highest) is seen only there.
    for (const double tilt : {robot.tilt_min, robot.tilt_max})
      for (int k = 0; k < options.limit_tilt_headings; ++k) {
        const double heading = 2.0 * kPi * k / options.limit_tilt_headings;
        axes.emplace_back(std::cos(tilt) * std::cos(heading), std::cos(tilt) * std::sin(heading),
                          std::sin(tilt));
      }
    for (const Eigen::Vector3d& axis : axes) {
      Orientation& o = orientations_.emplace_back();
      o.axis = axis;
      o.heading = std::atan2(axis.y(), axis.x());
      o.tilt = std::asin(std::clamp(axis.z(), -1.0, 1.0));
      o.R_world_camera = (Eigen::AngleAxisd(o.heading, Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(-o.tilt, Eigen::Vector3d::UnitY()))
                             .toRotationMatrix();
      o.axis = o.R_world_camera.col(0);
    }
    index_ = std::make_unique<DirectionIndex>(orientations_, context.side_threshold());
    fast_path_ = robot.pan_tilt_to_camera.isZero(0.0);
    const double pivot_offset = robot.base_to_pan_tilt.head<2>().norm();
    // A base within pivot_offset of a pivot standable with `clearance`
    // leaves the pivot at least clearance - offset from obstacles (less half
    // a cell diagonal of discretization).
    pivot_clearance_ = robot.clearance - pivot_offset - problem.map->resolution() * std::sqrt(2.0);
    threads_ = options.threads > 0
                   ? options.threads
                   : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }

  int orientation_count() const { return static_cast<int>(orientations_.size()); }

  // The grid positions (pivot xy) worth rating around `centre`.
  std::vector<Eigen::Vector2d> Positions(const Eigen::Vector2d& centre, double contractor) const {
    nbv_internal::HexGridSpec spec;
    spec.radius = options_.grid_radius;
    spec.extent = problem_.map->Extent();
    const std::vector<Eigen::Vector2d> grid = nbv_internal::HexGrid(centre, contractor, spec);
    std::vector<char> keep(grid.size(), 0);
    ParallelFor(static_cast<int>(grid.size()), threads_, [&](int i) {
      const Eigen::Vector2d& xy = grid[static_cast<std::size_t>(i)];
      if (!(problem_.map->ObstacleDistance(xy) >= pivot_clearance_)) return;
      const Eigen::Vector3d pivot(xy.x(), xy.y(), problem_.robot.base_to_pan_tilt.z());
      keep[static_cast<std::size_t>(i)] =
          !grid_.Within(pivot, context_.search_radius(), true).empty();
    });
    std::vector<Eigen::Vector2d> positions;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      if (keep[i]) positions.push_back(grid[i]);
    }
    return positions;
  }

  PositionResult Evaluate(const Eigen::Vector2d& pivot_xy) const {
    const std::size_t type_count = context_.types().size();
    const std::size_t orientation_count = orientations_.size();
    std::vector<double> utility(orientation_count * type_count, 0.0);
    const Eigen::Vector3d pivot(pivot_xy.x(), pivot_xy.y(), problem_.robot.base_to_pan_tilt.z());
    const std::vector<int> nearby = grid_.Within(pivot, context_.search_radius(), false);
    const auto& points = context_.points();
    const double side_threshold = context_.side_threshold();
    const double cos_side = context_.cos_side();
    const double normal_threshold = context_.normal_threshold();

    if (fast_path_) {
      // The camera sits at the pivot for every orientation: one direction
      // and one orientation utility per point.
      for (int i : nearby) {
        const ActivePoint& point = points[static_cast<std::size_t>(i)];
        const Eigen::Vector3d offset = point.p - pivot;
        const double distance = offset.norm();
        if (!(distance > 0.0)) continue;
        const Eigen::Vector3d direction = offset / distance;
        const TypeInfo& type = context_.types()[static_cast<std::size_t>(point.type)];
        double orientation_utility = -1.0;  // computed on the first hit
        for (int k : index_->Near(direction)) {
          const Orientation& orientation = orientations_[static_cast<std::size_t>(k)];
          if (!(orientation.axis.dot(direction) > cos_side)) continue;  // the common case
          const double positional = PositionalUtility(offset, distance, direction, orientation,
                                                      type, side_threshold, cos_side);
          if (positional <= 0.0) continue;
          if (orientation_utility < 0.0) {
            orientation_utility =
                point.weight * OrientationUtilityOf(point, direction, normal_threshold);
          }
          if (orientation_utility <= 0.0) break;
          utility[static_cast<std::size_t>(k) * type_count +
                  static_cast<std::size_t>(point.type)] += orientation_utility * positional;
        }
      }
    } else {
      for (std::size_t k = 0; k < orientation_count; ++k) {
        const Orientation& orientation = orientations_[k];
        const Eigen::Vector3d camera =
            pivot + orientation.R_world_camera * problem_.robot.pan_tilt_to_camera;
        for (int i : nearby) {
          const ActivePoint& point = points[static_cast<std::size_t>(i)];
          const Eigen::Vector3d offset = point.p - camera;
          const double distance = offset.norm();
          if (!(distance > 0.0)) continue;
          const Eigen::Vector3d direction = offset / distance;
          const TypeInfo& type = context_.types()[static_cast<std::size_t>(point.type)];
          const double positional = PositionalUtility(offset, distance, direction, orientation,
                                                      type, side_threshold, cos_side);
          if (positional <= 0.0) continue;
          utility[k * type_count + static_cast<std::size_t>(point.type)] +=
              point.weight * OrientationUtilityOf(point, direction, normal_threshold) * positional;
        }
      }
    }

    PositionResult result;
    for (std::size_t k = 0; k < orientation_count; ++k) {
      const double* u = &utility[k * type_count];
      double total = 0.0;
      for (std::size_t t = 0; t < type_count; ++t) total += u[t];
      if (!(total > 0.0)) continue;
      const Orientation& orientation = orientations_[k];
      const std::optional<RobotState> state =
          problem_.robot.Reach(pivot_xy, orientation.heading, orientation.tilt, problem_.current);
      if (!state) continue;
      if (!problem_.map->Standable(Eigen::Vector2d(state->x, state->y), problem_.robot.clearance)) {
        continue;
      }
      result.candidates.push_back(
          {*state, nbv_internal::InverseMotionCosts(problem_.robot, problem_.current, *state,
                                                    options_.travel_sigma)});
      result.type_utility.insert(result.type_utility.end(), u, u + type_count);
    }
    return result;
  }

  std::vector<PositionResult> EvaluateAll(const std::vector<Eigen::Vector2d>& positions) const {
    std::vector<PositionResult> results(positions.size());
    ParallelFor(static_cast<int>(positions.size()), threads_, [&](int i) {
      results[static_cast<std::size_t>(i)] = Evaluate(positions[static_cast<std::size_t>(i)]);
    });
    return results;
  }

 private:
  const NbvProblem& problem_;
  const NbvOptions& options_;
  const Context& context_;
  PointGrid grid_;
  std::vector<Orientation> orientations_;
  std::unique_ptr<DirectionIndex> index_;
  bool fast_path_ = true;
  double pivot_clearance_ = 0.0;
  int threads_ = 1;
};

struct Pick {
  RobotState state;
  std::vector<int> types;
  ViewRating rating;
};

std::string Format(double value) {
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

}  // namespace

NbvResult NextBestView(const NbvProblem& problem, const NbvOptions& options) {
  NbvResult result;
  if (problem.cloud == nullptr || problem.map == nullptr) {
    result.reason = "no prediction cloud or map";
    return result;
  }
  const Context context(problem, options);
  if (context.points().empty()) {
    result.reason = "no view is worth it: no active predictions (best utility 0 < min_utility " +
                    Format(options.min_utility) + ")";
    return result;
  }
  const Search search(problem, options, context);
  if (search.orientation_count() == 0) {
    result.reason = "no sampled orientation is within the tilt limits";
    return result;
  }
  const std::size_t type_count = context.types().size();
  const RobotModel& robot = problem.robot;
  Eigen::Vector2d centre =
      Eigen::Vector2d(problem.current.x, problem.current.y) +
      Eigen::Rotation2Dd(problem.current.yaw) * robot.base_to_pan_tilt.head<2>();
  std::optional<Pick> pick;
  double previous_rating = 0.0;
  for (int step = 0;; ++step) {
    double contractor = std::pow(0.5, step);
    std::vector<Eigen::Vector2d> positions = search.Positions(centre, contractor);
    while (positions.size() == 1 && contractor > options.epsilon) {
      contractor *= 0.5;
      positions = search.Positions(centre, contractor);
    }
    const std::vector<PositionResult> evaluated = search.EvaluateAll(positions);

    // U_max: the largest all-types utility of the step's candidates.
    double utility_max = 0.0;
    long long count = 0;
    for (const PositionResult& position : evaluated) {
      count += static_cast<long long>(position.candidates.size());
      for (std::size_t c = 0; c < position.candidates.size(); ++c) {
        double total = 0.0;
        for (std::size_t t = 0; t < type_count; ++t)
          total += position.type_utility[c * type_count + t];
        utility_max = std::max(utility_max, total);
      }
    }
    result.candidates += count;
    result.iterations = step + 1;
    if (count == 0) {
      if (pick) break;  // keep the last step's view
      result.reason =
          "no view is worth it: no reachable view sees an active prediction (best "
          "utility 0 < min_utility " +
          Format(options.min_utility) + ")";
      return result;
    }

    std::optional<Pick> best;
    double best_utility = 0.0;
    for (const PositionResult& position : evaluated) {
      for (std::size_t c = 0; c < position.candidates.size(); ++c) {
        const double* u = &position.type_utility[c * type_count];
        std::vector<int> types = ChooseTypes(options, context, u, utility_max);
        double utility = 0.0;
        for (int t : types) utility += u[static_cast<std::size_t>(t)];
        best_utility = std::max(best_utility, utility);
        if (!(utility > options.min_utility)) continue;
        const ViewRating rating =
            nbv_internal::CombineRating(options, position.candidates[c].motion, utility,
                                        utility_max, RecognitionFraction(context, types));
        if (!best || rating.rating > best->rating.rating) {
          best = Pick{position.candidates[c].state, std::move(types), rating};
        }
      }
    }
    if (!best) {
      if (pick) break;
      // The original moves anyway (with a warning); we say so instead.
      result.reason = "no view is worth it: best utility " + Format(best_utility) +
                      " < min_utility " + Format(options.min_utility);
      return result;
    }
    pick = std::move(best);
    if (std::abs(pick->rating.rating - previous_rating) <= options.epsilon ||
        step + 1 >= options.max_iterations) {
      break;
    }
    previous_rating = pick->rating.rating;
    centre = Eigen::Vector2d(pick->state.x, pick->state.y) +
             Eigen::Rotation2Dd(pick->state.yaw) * robot.base_to_pan_tilt.head<2>();
  }

  result.found = true;
  result.robot = pick->state;
  result.T_world_camera = robot.CameraPose(pick->state);
  result.rating = pick->rating;
  std::map<std::string, const Frustum*> frusta;  // of the searched types
  for (int t : pick->types) {
    const TypeInfo& type = context.types()[static_cast<std::size_t>(t)];
    result.types.push_back(type.name);
    frusta.emplace(type.name, &type.frustum);
  }
  for (const PredictionCloud::Point& point : problem.cloud->points()) {
    if (!point.active) continue;
    const auto frustum = frusta.find(point.pose.type);
    if (frustum == frusta.end()) continue;
    if (frustum->second->Sees(result.T_world_camera, point.pose.T_world_object.translation()))
      ++result.covered_poses;
  }
  return result;
}

ViewRating RateView(const NbvProblem& problem, const NbvOptions& options, const RobotState& state,
                    const std::vector<std::string>& types, double utility_max) {
  const MotionCosts motion =
      nbv_internal::InverseMotionCosts(problem.robot, problem.current, state, options.travel_sigma);
  if (problem.cloud == nullptr) {
    return nbv_internal::CombineRating(options, motion, 0.0, utility_max, 0.0);
  }
  const Context context(problem, options);
  const std::vector<double> type_utility = context.TypeUtilities(problem.robot.CameraPose(state));
  std::vector<int> chosen;
  double utility = 0.0;
  for (std::size_t t = 0; t < context.types().size(); ++t) {
    if (std::find(types.begin(), types.end(), context.types()[t].name) == types.end()) continue;
    chosen.push_back(static_cast<int>(t));
    utility += type_utility[t];
  }
  const double normalizer = utility_max > 0.0 ? utility_max : utility;
  return nbv_internal::CombineRating(options, motion, utility, normalizer,
                                     RecognitionFraction(context, chosen));
}

}  // namespace sightline::core
