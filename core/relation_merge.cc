#include "core/relation_merge.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "core/symmetry.h"

namespace sightline::core {
namespace {

struct Cluster {
  Eigen::Isometry3d first;
  Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
  Eigen::Vector4d quaternion_sum = Eigen::Vector4d::Zero();  // signs aligned with the first
  int count = 0;
};

struct CellHash {
  size_t operator()(const Eigen::Vector3i& c) const {
    return static_cast<size_t>(c.x()) * 73856093u ^ static_cast<size_t>(c.y()) * 19349663u ^
           static_cast<size_t>(c.z()) * 83492791u;
  }
};

// One greedy pass: each relation joins the first cluster, in order, whose
// seed is near enough, else it seeds a new one. `seeds` start the clusters.
std::vector<Cluster> Assign(const std::vector<Eigen::Isometry3d>& relations,
                            const std::vector<Eigen::Isometry3d>& seeds, double join,
                            double join_deg, const ObjectSymmetry& compare) {
  std::vector<Cluster> clusters;
  std::unordered_map<Eigen::Vector3i, std::vector<int>, CellHash> cells;
  auto seed = [&](const Eigen::Isometry3d& pose) {
    clusters.push_back({pose});
    const Eigen::Vector3i cell((pose.translation() / join).array().floor().cast<int>());
    cells[cell].push_back(static_cast<int>(clusters.size()) - 1);
  };
  for (const Eigen::Isometry3d& s : seeds) seed(s);
  for (const Eigen::Isometry3d& r : relations) {
    const Eigen::Vector3i cell((r.translation() / join).array().floor().cast<int>());
    int found = -1;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(cell + Eigen::Vector3i(dx, dy, dz));
          if (it == cells.end()) continue;
          for (int c : it->second) {
            if (found >= 0 && c > found) break;
            const Eigen::Isometry3d& first = clusters[c].first;
            if ((first.translation() - r.translation()).norm() <= join &&
                OrientationDeviationDeg(r.linear(), first.linear(), compare) <= join_deg &&
                (IsSymmetric(compare) || (first.linear().transpose() * first.translation() -
                                          r.linear().transpose() * r.translation())
                                                 .norm() <= join)) {
              found = c;
              break;
            }
          }
        }
      }
    }
    if (found < 0) {
      seed(r);
      found = static_cast<int>(clusters.size()) - 1;
    }
    Cluster& cluster = clusters[found];
    cluster.position_sum += r.translation();
    Eigen::Vector4d q = Eigen::Quaterniond(r.linear()).coeffs();
    if (q.dot(Eigen::Quaterniond(cluster.first.linear()).coeffs()) < 0) q = -q;
    cluster.quaternion_sum += q;
    ++cluster.count;
  }
  std::erase_if(clusters, [](const Cluster& c) { return c.count == 0; });
  return clusters;
}

Eigen::Isometry3d Mean(const Cluster& cluster, const ObjectSymmetry& compare) {
  Eigen::Isometry3d mean = cluster.first;
  mean.translation() = cluster.position_sum / cluster.count;
  if (!IsSymmetric(compare))
    mean.linear() = Eigen::Quaterniond(cluster.quaternion_sum.normalized()).toRotationMatrix();
  return mean;
}

}  // namespace

std::vector<Eigen::Isometry3d> MergeRelations(const std::vector<Eigen::Isometry3d>& relations,
                                              const RelationMerge& merge,
                                              const ObjectSymmetry& compare) {
  const double radius = merge.distance;
  const double angle_deg = merge.angle * 180.0 / std::numbers::pi;
  if (!(radius > 0.0) || relations.size() < 2) return relations;
  std::vector<Eigen::Isometry3d> kept;
  if (!merge.means) {
    // Few relations: compared by each coordinate and rotation element.
    const double rotation = std::sin(merge.angle);
    for (const Eigen::Isometry3d& r : relations) {
      if (std::none_of(kept.begin(), kept.end(), [&](const Eigen::Isometry3d& q) {
            return (q.translation() - r.translation()).cwiseAbs().maxCoeff() < radius &&
                   (q.linear() - r.linear()).cwiseAbs().maxCoeff() < rotation;
          })) {
        kept.push_back(r);
      }
    }
    return kept;
  }
  // Means of clusters half as wide, most populous first, lie at the centres
  // of the clouds, where whatever order the relations came in would often
  // start a cluster at a cloud's edge.
  std::vector<Cluster> halves = Assign(relations, {}, radius / 2.0, angle_deg / 2.0, compare);
  std::stable_sort(halves.begin(), halves.end(),
                   [](const Cluster& a, const Cluster& b) { return a.count > b.count; });
  std::vector<Eigen::Isometry3d> seeds;
  seeds.reserve(halves.size());
  for (const Cluster& c : halves) seeds.push_back(Mean(c, compare));
  for (const Cluster& c : Assign(relations, seeds, radius, angle_deg, compare))
    kept.push_back(c.first);
  return kept;
}

}  // namespace sightline::core
