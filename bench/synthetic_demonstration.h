#pragma once
// A synthetic scene category of any size for the topology benchmarks: the
// objects form groups of up to five that keep their layout (1 cm jitter)
// while each group slides and turns on the table independently, so some
// relations are rigid and others vary, as on a real breakfast table.

#include <Eigen/Geometry>
#include <random>
#include <string>

#include "bench/bench_data.h"

namespace sightline::bench {

inline Category SyntheticCategory(int objects, int snapshots, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> place(-0.25, 0.25);
  std::normal_distribution<double> jitter(0.0, 0.01);
  std::uniform_real_distribution<double> slide(-0.15, 0.15);
  std::uniform_real_distribution<double> turn(-0.5, 0.5);
  constexpr int kGroup = 5;
  const int groups = (objects + kGroup - 1) / kGroup;
  std::vector<Eigen::Vector3d> group_centre;
  for (int g = 0; g < groups; ++g) group_centre.emplace_back(0.8 * g, 0.0, 0.75);
  std::vector<Eigen::Isometry3d> layout;  // object in its group's frame
  for (int i = 0; i < objects; ++i) {
    layout.push_back(core::MakePose(
        {place(rng), place(rng), 0.0},
        Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * place(rng), Eigen::Vector3d::UnitZ()))));
  }
  Category category;
  category.name = "synthetic_" + std::to_string(objects);
  for (int t = 0; t < snapshots; ++t) {
    core::Snapshot snapshot;
    std::vector<Eigen::Isometry3d> group_pose;
    for (int g = 0; g < groups; ++g) {
      group_pose.push_back(core::MakePose(
          group_centre[g] + Eigen::Vector3d(slide(rng), slide(rng), 0.0),
          Eigen::Quaterniond(Eigen::AngleAxisd(turn(rng), Eigen::Vector3d::UnitZ()))));
    }
    for (int i = 0; i < objects; ++i) {
      Eigen::Isometry3d pose = group_pose[i / kGroup] * layout[i];
      pose.translation() += Eigen::Vector3d(jitter(rng), jitter(rng), 0.0);
      snapshot.objects.push_back({"Object" + std::to_string(i), "1", pose, 1.0});
    }
    category.snapshots.push_back(std::move(snapshot));
  }
  return category;
}

}  // namespace sightline::bench
