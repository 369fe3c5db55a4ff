// Learning from a continuous recording (bench/RESULTS.md, "Learning from
// many snapshots"). Not a timed test: it prints a table.
//
// A robot that records a demonstration at 10 Hz sends thousands of
// snapshots of few arrangements. For each --snapshots count, a category's
// own snapshots are stretched to that many frames: each arrangement is held
// for an equal run of frames, every frame under detector noise
// (--noise-cm, --noise-deg). The recording is learned with the default
// options (what `sightline learn` does, --threads like --selection-threads)
// in a child process of its own, so its peak memory is that job's alone, and
// the learned model recognizes the category's own, noise-free snapshots.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_data.h"
#include "bench/synthetic_demonstration.h"
#include "core/learner.h"
#include "core/scene_recognizer.h"
#include "tests/support/perturbation.h"

namespace sightline::bench {
namespace {

struct Settings {
  std::vector<int> snapshots = {100, 500, 2000, 5000};
  double noise_cm = 1.0;
  double noise_deg = 2.0;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

// What a child reports back through its pipe.
struct Outcome {
  int ok = 0;
  double learning_s = 0.0;
  double false_positive_rate = 0.0;
  double false_negative_rate = 0.0;
  long long stored_relation_poses = 0;
  int relations = 0;
  double recognition_us = 0.0;  // median CPU over the category's own snapshots
  char termination[64] = {};
};

std::vector<core::Snapshot> Recording(const Category& category, int frames, const Settings& s) {
  std::mt19937 rng(7);
  std::vector<core::Snapshot> out;
  out.reserve(frames);
  const size_t arrangements = category.snapshots.size();
  for (int t = 0; t < frames; ++t) {
    const core::Snapshot& held = category.snapshots[t * arrangements / frames];
    out.push_back({testing::WithDetectorNoise(held.objects, s.noise_cm / 100.0, s.noise_deg, rng)});
  }
  return out;
}

Outcome LearnRecording(const Category& category, int frames, const Settings& s) {
  const std::vector<core::Snapshot> recording = Recording(category, frames, s);
  core::LearnOptions options;
  options.symmetries = category.symmetries;
  options.selection.evaluator.threads = s.threads;
  const auto start = std::chrono::steady_clock::now();
  const core::LearnResult learned = core::Learn(category.name, recording, options);
  Outcome outcome;
  outcome.learning_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::snprintf(outcome.termination, sizeof outcome.termination, "%s",
                learned.summary.termination.c_str());
  if (!learned.ok()) return outcome;
  outcome.ok = 1;
  outcome.false_positive_rate = learned.summary.false_positive_rate;
  outcome.false_negative_rate = learned.summary.false_negative_rate;
  outcome.stored_relation_poses = learned.summary.stored_relation_poses;
  outcome.relations = learned.summary.relation_count;
  outcome.recognition_us = OwnSnapshotsMedianUs(category, core::SceneRecognizer(learned.model()));
  return outcome;
}

// Runs one learning in a child; its peak resident set comes from wait4.
void Row(const Category& category, int frames, const Settings& s, double* baseline_us) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  std::fflush(stdout);
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error("fork failed");
  if (child == 0) {
    close(fds[0]);
    const Outcome outcome = LearnRecording(category, frames, s);
    const ssize_t written = write(fds[1], &outcome, sizeof outcome);
    _exit(written == static_cast<ssize_t>(sizeof outcome) ? 0 : 1);
  }
  close(fds[1]);
  Outcome outcome;
  const ssize_t got = read(fds[0], &outcome, sizeof outcome);
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(child, &status, 0, &usage);
  if (got != static_cast<ssize_t>(sizeof outcome) || !outcome.ok) {
    std::printf("| %s | %d | failed (%s) | | | | | | |\n", category.name.c_str(), frames,
                got == static_cast<ssize_t>(sizeof outcome) ? outcome.termination : "child died");
    return;
  }
  if (*baseline_us <= 0) *baseline_us = outcome.recognition_us;
  char false_positives[16] = "–";  // no invalid configuration drawn
  if (outcome.false_positive_rate >= 0)
    std::snprintf(false_positives, sizeof false_positives, "%.1f",
                  100.0 * outcome.false_positive_rate);
  std::printf("| %s | %d | %.1f | %s | %s | %.1f | %d | %lld | %.1f (%.2f×) | %.0f |\n",
              category.name.c_str(), frames, outcome.learning_s, outcome.termination,
              false_positives, 100.0 * std::max(0.0, outcome.false_negative_rate),
              outcome.relations, outcome.stored_relation_poses, outcome.recognition_us,
              outcome.recognition_us / *baseline_us, usage.ru_maxrss / 1024.0);
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  using namespace sightline;
  bench::Settings settings;
  std::vector<std::string> only;
  int synthetic_objects = 0;
  CLI::App app{"Learning from a continuous recording of many snapshots"};
  app.add_option("--snapshots", settings.snapshots, "recording lengths (repeatable)");
  app.add_option("--category", only, "only these categories (repeatable)");
  app.add_option("--noise-cm", settings.noise_cm, "detector position noise per coordinate");
  app.add_option("--noise-deg", settings.noise_deg, "detector rotation noise");
  app.add_option("--threads", settings.threads, "evaluation threads (--selection-threads)");
  app.add_option("--synthetic-objects", synthetic_objects,
                 "also a synthetic scene of this many objects, 20 arrangements");
  CLI11_PARSE(app, argc, argv);

  std::vector<bench::Category> categories;
  if (auto dir = bench::FindDataOrExplain("learning_scale_bench")) {
    categories = bench::LoadAllCategories(*dir);
  }
  if (synthetic_objects > 0)
    categories.push_back(bench::SyntheticCategory(synthetic_objects, 20, 1));

  std::printf(
      "Noise %.1f cm / %.1f°, %d threads; recognition: median CPU µs over the category's own "
      "snapshots, × the first row's; peak: the learning process's maximum resident set\n\n",
      settings.noise_cm, settings.noise_deg, settings.threads);
  std::printf(
      "| category | snapshots | learning s | termination | FP %% | FN %% | relations | relation "
      "poses | recognition µs | peak MB |\n|---|---:|---:|---|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& category : categories) {
    if (!only.empty() && std::find(only.begin(), only.end(), category.name) == only.end()) continue;
    double baseline_us = 0.0;
    for (int frames : settings.snapshots) bench::Row(category, frames, settings, &baseline_us);
  }
  return 0;
}
