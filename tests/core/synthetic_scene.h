#pragma once
// Small synthetic demonstrations for core unit tests: objects on a plane,
// each snapshot the same layout with a little deterministic jitter.

#include <random>
#include <string>
#include <vector>

#include "core/scene_object.h"

namespace sightline::core::testing {

inline ObjectObservation Object(const std::string& type, const Eigen::Vector3d& position,
                                double yaw = 0.0) {
  ObjectObservation o;
  o.type = type;
  o.id = "1";
  o.pose = MakePose(position, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
  return o;
}

// `layout` jittered by up to `jitter` metres per axis in every snapshot.
inline std::vector<Snapshot> Jittered(const std::vector<ObjectObservation>& layout, int count,
                                      double jitter, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> offset(-jitter, jitter);
  std::vector<Snapshot> snapshots(count);
  for (auto& snapshot : snapshots) {
    for (ObjectObservation o : layout) {
      o.pose.translation() += Eigen::Vector3d(offset(rng), offset(rng), 0.0);
      snapshot.objects.push_back(o);
    }
  }
  return snapshots;
}

}  // namespace sightline::core::testing
