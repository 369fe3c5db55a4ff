// Next-best-view on the original's lab map against its measured runtimes
// (../shared/data/benchmarks/peer_results_nbv.json, whose "inputs" describe
// the setup):
//   NextBestView/n:<N>/threads:<T>   one NextBestView call from the start
//       state with N predicted poses (100, 1000, 5000 from the benchmark
//       files; 20000 generated the same way, seeded), T rating threads
// The map's distance transform and the cloud's normals are built once,
// outside the measurement (the original's costmap and set_point_cloud are
// separate calls too). Before the benchmarks, a table of the chosen views,
// their ratings and our rating of the original's view is printed.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "core/next_best_view/next_best_view.h"
#include "tests/support/lab_data.h"

namespace sightline::bench {
namespace {

constexpr double kPi = EIGEN_PI;
constexpr int kRepetitions = 5;

// As the benchmark files were made: alternating Cup/PlateDeep, uniform in
// x -1.3 +- 0.3, y 0.6 +- 0.3, z 0.75 +- 0.05, object y axis pointing down
// (Rz(random yaw) * Rx(-90 deg)), so all normals point up.
std::vector<core::PredictedPose> GeneratePoses(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dx(-0.3, 0.3), dz(-0.05, 0.05), yaw(-kPi, kPi);
  std::vector<core::PredictedPose> poses;
  for (int i = 0; i < n; ++i) {
    core::PredictedPose pose;
    pose.type = i % 2 == 0 ? "Cup" : "PlateDeep";
    pose.id = "0";
    const double x = -1.3 + dx(rng), y = 0.6 + dx(rng), z = 0.75 + dz(rng);
    pose.T_world_object.translation() = Eigen::Vector3d(x, y, z);
    pose.T_world_object.linear() = (Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
    poses.push_back(pose);
  }
  return poses;
}

struct Peer {
  double seconds_1 = 0.0, seconds_2 = 0.0, rating = 0.0, utility = 0.0;
  int iterations = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

std::map<int, Peer> LoadPeer(const std::filesystem::path& file) {
  std::map<int, Peer> peers;
  const nlohmann::json document = nlohmann::json::parse(testing::ReadFile(file));
  for (const auto& r : document.at("results")) {
    Peer peer;
    peer.seconds_1 = r.at("seconds_1_thread");
    peer.seconds_2 = r.at("seconds_2_threads");
    peer.rating = r.at("rating");
    peer.utility = r.at("utility_unweighted");
    peer.iterations = r.at("iterations");
    const auto& p = r.at("camera_position");
    const auto& q = r.at("camera_orientation_wxyz");
    peer.T_world_camera.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    peer.T_world_camera.linear() = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(),
                                                      q[2].get<double>(), q[3].get<double>())
                                       .normalized()
                                       .toRotationMatrix();
    peers[r.at("n").get<int>()] = peer;
  }
  return peers;
}

struct Input {
  int n = 0;
  std::unique_ptr<core::PredictionCloud> cloud;
  core::NbvProblem problem;
};

void Run(benchmark::State& state, const Input* input, int threads) {
  core::NbvOptions options;
  options.threads = threads;
  core::NbvResult result;
  for (auto _ : state) {
    result = core::NextBestView(input->problem, options);
    benchmark::DoNotOptimize(result.rating.rating);
  }
  state.counters["iterations"] = result.iterations;
  state.counters["candidates"] = static_cast<double>(result.candidates);
}

double MedianSeconds(const Input& input, int threads, int runs) {
  core::NbvOptions options;
  options.threads = threads;
  std::vector<double> seconds;
  for (int i = 0; i < runs; ++i) {
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(core::NextBestView(input.problem, options).rating.rating);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds[seconds.size() / 2];
}

std::string Describe(const core::NbvResult& result) {
  const Eigen::Vector3d c = result.T_world_camera.translation();
  const Eigen::Vector3d a = result.T_world_camera.linear().col(0);
  char text[160];
  std::snprintf(text, sizeof(text), "(%.3f, %.3f, %.3f) yaw %.1f° pitch %.1f°", c.x(), c.y(), c.z(),
                std::atan2(a.y(), a.x()) * 180.0 / kPi, std::asin(a.z()) * 180.0 / kPi);
  return text;
}

// The summary table (markdown, for RESULTS.md): median of 11 calls each.
void PrintTable(const std::vector<std::unique_ptr<Input>>& inputs,
                const std::map<int, Peer>& peers) {
  std::printf(
      "| N | ours 1 thread s | ours 2 threads s | theirs 1 / 2 threads s | ratio 1 / 2 threads "
      "| our view | our rating (utility, iterations) | theirs by our rating (utility) | "
      "theirs by their rating |\n|---:|---:|---:|---:|---:|---|---|---|---:|\n");
  for (const auto& input : inputs) {
    const double s1 = MedianSeconds(*input, 1, 11);
    const double s2 = MedianSeconds(*input, 2, 11);
    core::NbvOptions options;
    const core::NbvResult result = core::NextBestView(input->problem, options);
    const auto peer = peers.find(input->n);
    std::string theirs_time = "—", ratio = "—", theirs_ours = "—", theirs_own = "—";
    if (peer != peers.end()) {
      char text[128];
      std::snprintf(text, sizeof(text), "%.3f / %.3f", peer->second.seconds_1,
                    peer->second.seconds_2);
      theirs_time = text;
      std::snprintf(text, sizeof(text), "%.0f× / %.0f×", peer->second.seconds_1 / s1,
                    peer->second.seconds_2 / s2);
      ratio = text;
      const auto state =
          input->problem.robot.ReachCameraPose(peer->second.T_world_camera, input->problem.current);
      const core::ViewRating rated = core::RateView(
          input->problem, options, *state, {"Cup", "PlateDeep"}, result.rating.utility_max);
      std::snprintf(text, sizeof(text), "%.4f (%.2f)", rated.rating, rated.utility);
      theirs_ours = text;
      std::snprintf(text, sizeof(text), "%.4f (%.2f, %d it.)", peer->second.rating,
                    peer->second.utility, peer->second.iterations);
      theirs_own = text;
    }
    std::printf("| %d | %.4f | %.4f | %s | %s | %s, %s | %.4f (%.2f, %d it.) | %s | %s |\n",
                input->n, s1, s2, theirs_time.c_str(), ratio.c_str(), Describe(result).c_str(),
                result.types.size() == 2 ? "both types" : result.types.front().c_str(),
                result.rating.rating, result.rating.utility, result.iterations, theirs_ours.c_str(),
                theirs_own.c_str());
  }
  std::printf("\n");
  std::fflush(stdout);
}

int Main(int argc, char** argv) {
  // --no-table: only the benchmarks (e.g. to profile one of them).
  bool table = true;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--no-table") {
      table = false;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  const auto data_dir = FindDataOrExplain("nbv_bench");
  if (!data_dir) return 0;

  const core::OccupancyMap map = testing::LoadOccupancyMap(*data_dir / "env/lab_map.json");
  const core::NormalTable normals = testing::LoadNormals(*data_dir / "env/object_database.json");
  const std::map<int, Peer> peers = LoadPeer(*data_dir / "benchmarks/peer_results_nbv.json");

  std::vector<std::unique_ptr<Input>> inputs;
  for (int n : {100, 1000, 5000, 20000}) {
    auto input = std::make_unique<Input>();
    input->n = n;
    std::vector<core::PredictedPose> poses =
        n <= 5000 ? testing::LoadPredictedPoses(*data_dir / ("benchmarks/nbv_predicted_poses_" +
                                                             std::to_string(n) + ".json"))
                  : GeneratePoses(n, /*seed=*/20000u);
    input->cloud = std::make_unique<core::PredictionCloud>(std::move(poses), normals);
    input->problem.cloud = input->cloud.get();
    input->problem.map = &map;
    input->problem.robot.base_to_pan_tilt = Eigen::Vector3d(0.0, 0.055, 1.486);
    input->problem.current = core::RobotState{-1.1, -0.34, 110.0 * kPi / 180.0, 0.0, 0.0};
    inputs.push_back(std::move(input));
  }

  // The summary table (markdown, for RESULTS.md): median of 11 calls each.
  if (table) PrintTable(inputs, peers);

  for (const auto& input : inputs) {
    for (int threads : {1, 2}) {
      benchmark::RegisterBenchmark(
          ("NextBestView/n:" + std::to_string(input->n) + "/threads:" + std::to_string(threads))
              .c_str(),
          [in = input.get(), threads](benchmark::State& state) { Run(state, in, threads); })
          ->Repetitions(kRepetitions)
          ->ReportAggregatesOnly(true)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) { return sightline::bench::Main(argc, argv); }
