#pragma once
// The costliest category for topology selection, for tests and benchmarks
// of learning's bounds: every object seen in every snapshot, each at a
// random pose, so nothing is rigid and every pair is seen together.

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "core/scene_object.h"

namespace sightline::testing {

inline std::vector<core::Snapshot> ScatteredScene(int objects, int snapshots, uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<core::Snapshot> out(snapshots);
  for (core::Snapshot& snapshot : out) {
    for (int i = 0; i < objects; ++i) {
      const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
      snapshot.objects.push_back(
          {"Object" + std::to_string(i), "1", core::MakePose({u(rng), u(rng), u(rng)}, q), 1.0});
    }
  }
  return out;
}

}  // namespace sightline::testing
