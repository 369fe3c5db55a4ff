#include "core/heuristic_trainer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>

namespace sightline::core {
namespace {

struct Match {
  int first = 0;
  int second = 0;
  double confidence = 0.0;
  double distance = 0.0;
};

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double denominator = a.norm() * b.norm();
  if (denominator <= 0.0) return 0.0;
  return std::acos(std::clamp(a.dot(b) / denominator, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

double OrientationAngleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / std::numbers::pi;
}

// How stable `second` is as seen from `first`; nullopt if not admissible.
std::optional<Match> Rate(const Tracks& tracks, int first, int second,
                          const HeuristicOptions& options) {
  std::vector<int> common;
  for (int t = 0; t < tracks.snapshot_count; ++t) {
    if (tracks.poses[first][t] && tracks.poses[second][t]) common.push_back(t);
  }
  if (common.empty() ||
      static_cast<double>(common.size()) < options.together_ratio * tracks.snapshot_count) {
    return std::nullopt;
  }
  double distance = 0.0;
  int breaks = 0;
  std::optional<Eigen::Vector3d> reference_direction;
  std::optional<double> reference_orientation;
  for (int t : common) {
    const Eigen::Isometry3d& a = *tracks.poses[first][t];
    const Eigen::Isometry3d& b = *tracks.poses[second][t];
    distance += (b.translation() - a.translation()).norm();
    const Eigen::Vector3d direction = a.linear().transpose() * (b.translation() - a.translation());
    const double orientation = OrientationAngleDeg(a, b);
    if (!reference_direction) {
      reference_direction = direction;
      reference_orientation = orientation;
      continue;
    }
    const bool direction_break = AngleDeg(*reference_direction, direction) > options.max_angle_deg;
    const bool orientation_break =
        options.check_orientation &&
        std::abs(orientation - *reference_orientation) > options.max_angle_deg;
    if (direction_break || orientation_break) {
      ++breaks;
      reference_direction = direction;
      reference_orientation = orientation;
    }
  }
  const double n = static_cast<double>(common.size());
  if (!(breaks < n * options.static_break_ratio)) return std::nullopt;
  return Match{first, second, 1.0 - breaks / n, distance / n};
}

// The reference of a joined pair, by the rule for a single ISM (§3.1).
int JoinedReference(const Tracks& tracks, int a, int b) {
  Tracks pair;
  pair.objects = {tracks.objects[a], tracks.objects[b]};
  pair.poses = {tracks.poses[a], tracks.poses[b]};
  pair.snapshot_count = tracks.snapshot_count;
  return ChooseReferenceObject(pair) == 0 ? a : b;
}

}  // namespace

RelationTopology HeuristicTopology(const Tracks& tracks, const HeuristicOptions& options,
                                   const Interruption& interruption) {
  const int n = static_cast<int>(tracks.objects.size());
  // Each cluster of the agglomeration, seen from outside as its reference object.
  std::vector<int> groups(n);
  std::iota(groups.begin(), groups.end(), 0);
  std::vector<Relation> relations;
  // A cluster is rated as its reference, one of the objects: each ordered
  // pair is rated once, whatever the number of rounds.
  std::vector<std::optional<std::optional<Match>>> rated(static_cast<size_t>(n) * n);
  auto rate = [&](int first, int second) -> const std::optional<Match>& {
    auto& rating = rated[static_cast<size_t>(first) * n + second];
    if (!rating) rating = Rate(tracks, first, second, options);
    return *rating;
  };
  while (groups.size() > 2 && !interruption.Interrupted()) {
    std::optional<Match> best;
    for (int first : groups) {
      if (interruption.Interrupted()) break;
      // Per first object its nearest admissible partner, as the original does.
      std::optional<Match> nearest;
      for (int second : groups) {
        if (first == second) continue;
        const std::optional<Match>& match = rate(first, second);
        if (match && (!nearest || match->distance < nearest->distance)) nearest = match;
      }
      if (nearest &&
          (!best || nearest->confidence > best->confidence ||
           (nearest->confidence == best->confidence && nearest->distance < best->distance))) {
        best = nearest;
      }
    }
    if (!best || best->confidence <= options.min_confidence) break;
    relations.push_back({best->first, best->second});
    const int reference = JoinedReference(tracks, best->first, best->second);
    std::erase_if(groups, [&](int g) { return g == best->first || g == best->second; });
    groups.push_back(reference);
  }
  // The root: a star over what is left, around the §3.1 reference.
  Tracks rest;
  rest.snapshot_count = tracks.snapshot_count;
  for (int g : groups) {
    rest.objects.push_back(tracks.objects[g]);
    rest.poses.push_back(tracks.poses[g]);
  }
  const int center = groups[ChooseReferenceObject(rest)];
  for (int g : groups) {
    if (g != center) relations.push_back({center, g});
  }
  return RelationTopology(n, std::move(relations));
}

}  // namespace sightline::core
