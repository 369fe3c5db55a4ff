#include "core/topology_selection/test_set.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

#include "core/parallel_for.h"

namespace sightline::core {
namespace {

// Labelling runs in batches so draws can be labelled in parallel while the
// set still stops at the same draw whatever the thread count.
constexpr int kBatch = 64;
constexpr int kMinDrawsBeforeGivingUp = 1000;

std::vector<std::vector<int>> CoOccurrenceSnapshots(const Tracks& tracks) {
  const int n = static_cast<int>(tracks.objects.size());
  std::vector<std::vector<int>> together(n * n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a == b) continue;
      for (int t = 0; t < tracks.snapshot_count; ++t) {
        if (tracks.poses[a][t] && tracks.poses[b][t]) together[a * n + b].push_back(t);
      }
    }
  }
  return together;
}

}  // namespace

bool Accepts(const SceneRecognizer& recognizer, const std::vector<ObjectObservation>& objects,
             double threshold, long long& work) {
  RecognitionOptions options;
  options.max_instances = 1;
  options.min_confidence = threshold;  // lets recognition skip what cannot reach it
  options.graded = false;              // an arrangement is in or out
  const auto instances = recognizer.Recognize(objects, options, work);
  return !instances.empty() && instances.front().confidence >= threshold;
}

TestSet GenerateTestSet(const Tracks& tracks, const SceneRecognizer& complete,
                        const TestSetOptions& options, int threads,
                        const std::function<bool(double)>& progress) {
  const double threshold = options.confidence_threshold;
  return GenerateTestSet(
      tracks,
      [&](const std::vector<ObjectObservation>& objects) {
        long long work = 0;
        return Accepts(complete, objects, threshold, work);
      },
      options, threads, progress);
}

TestSet GenerateTestSet(const Tracks& tracks, const Labeller& is_valid,
                        const TestSetOptions& options, int threads,
                        const std::function<bool(double)>& progress) {
  TestSet set;
  const int n = static_cast<int>(tracks.objects.size());
  if (n == 0 || tracks.snapshot_count == 0) return set;
  const auto together = CoOccurrenceSnapshots(tracks);
  std::mt19937_64 rng(options.seed);
  auto uniform = [&](int size) { return std::uniform_int_distribution<int>(0, size - 1)(rng); };
  const int max_tries = (n + tracks.snapshot_count) * 100;

  auto draw = [&]() -> std::optional<TestConfiguration> {
    for (int attempt = 0; attempt < max_tries; ++attempt) {
      const int r = uniform(n);
      const int s = uniform(tracks.snapshot_count);
      const auto& reference = tracks.poses[r][s];
      if (!reference) continue;
      TestConfiguration configuration;
      configuration.reference_object = r;
      for (int j = 0; j < n; ++j) {
        Eigen::Isometry3d pose = *reference;
        if (j != r) {
          const std::vector<int>& snapshots = together[r * n + j];
          if (snapshots.empty()) continue;  // never seen with the reference
          const int t = snapshots[uniform(static_cast<int>(snapshots.size()))];
          pose = *reference * tracks.poses[r][t]->inverse(Eigen::Isometry) * *tracks.poses[j][t];
        }
        configuration.objects.push_back({tracks.objects[j].type, tracks.objects[j].id, pose, 1.0});
      }
      return configuration;
    }
    return std::nullopt;
  };

  // Both kinds count: the invalid ones for false positives, the valid ones
  // for false negatives.
  auto full = [&] {
    return static_cast<int>(set.invalid.size()) >= options.invalid_target &&
           static_cast<int>(set.valid.size()) >= options.valid_target;
  };
  while (set.draws < options.max_draws && !full()) {
    std::vector<TestConfiguration> batch;
    for (int i = 0; i < kBatch && set.draws + static_cast<int>(batch.size()) < options.max_draws;
         ++i) {
      auto configuration = draw();
      if (!configuration) break;
      batch.push_back(std::move(*configuration));
    }
    if (batch.empty()) break;
    std::vector<char> valid(batch.size());
    ParallelFor(static_cast<int>(batch.size()), threads,
                [&](int i) { valid[i] = is_valid(batch[i].objects); });
    for (size_t i = 0; i < batch.size() && !full(); ++i) {
      ++set.draws;
      if (!valid[i]) {
        if (static_cast<int>(set.invalid.size()) < options.invalid_target)
          set.invalid.push_back(std::move(batch[i]));
      } else if (static_cast<int>(set.valid.size()) < options.valid_target) {
        set.valid.push_back(std::move(batch[i]));
      }
    }
    const double found =
        std::min(static_cast<double>(set.invalid.size()) / std::max(1, options.invalid_target),
                 static_cast<double>(set.valid.size()) / std::max(1, options.valid_target));
    if (progress && !progress(std::max(found, static_cast<double>(set.draws) / options.max_draws)))
      return set;
    // Groups that move independently rarely give a valid mixture: once the
    // invalid ones are found, the drawing stops where the rate of valid
    // ones so far would not reach half the target by the last draw.
    const int valid_found = static_cast<int>(set.valid.size());
    if (static_cast<int>(set.invalid.size()) >= options.invalid_target &&
        valid_found < options.valid_target && set.draws >= kMinDrawsBeforeGivingUp &&
        valid_found +
                static_cast<double>(valid_found) / set.draws * (options.max_draws - set.draws) <
            0.5 * options.valid_target)
      break;
  }
  // Then demonstrated arrangements stand in, in a seeded order: a model
  // must accept what it was shown, and false negatives stay measurable.
  std::vector<int> order(tracks.snapshot_count);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  for (int t : order) {
    if (static_cast<int>(set.valid.size()) >= options.valid_target) break;
    TestConfiguration configuration;
    for (int j = 0; j < n && tracks.poses[j][t]; ++j)
      configuration.objects.push_back(
          {tracks.objects[j].type, tracks.objects[j].id, *tracks.poses[j][t], 1.0});
    if (static_cast<int>(configuration.objects.size()) == n && is_valid(configuration.objects)) {
      set.valid.push_back(std::move(configuration));
      ++set.demonstrated;
    }
  }
  return set;
}

std::vector<TestConfiguration> ScatteredConfigurations(const TestSet& set, int count,
                                                       uint64_t seed) {
  std::vector<TestConfiguration> out;
  if (set.valid.empty()) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> distance(0.3, 1.0);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (int i = 0; i < count; ++i) {
    TestConfiguration configuration = set.valid[i % set.valid.size()];
    std::vector<ObjectObservation>& objects = configuration.objects;
    std::vector<int> order(objects.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    const size_t moved = std::max<size_t>(1, objects.size() / 2);
    for (size_t k = 0; k < moved && k < order.size(); ++k) {
      Eigen::Isometry3d& pose = objects[order[k]].pose;
      const double heading = angle(rng);
      pose.translation() +=
          distance(rng) * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
      pose.linear() = Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()) * pose.linear();
    }
    out.push_back(std::move(configuration));
  }
  return out;
}

}  // namespace sightline::core
