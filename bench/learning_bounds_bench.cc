// What a hostile category costs a learning job (bench/RESULTS.md, "Bounds
// on a learning job"). Not a timed test: it prints a table.
//
// Each row is a scattered category (tests/support/scattered_scene.h: every
// object in every snapshot at a random pose, every pair seen together) of
// --objects x --snapshots, learned with the default `sightline learn`
// options in a child process of its own, twice:
//   - under the server's default memory limit: refused or learned, how
//     long until it said so, and the child's peak;
//   - with no limit, stopped --stop-after seconds in (CancelJob, SIGTERM):
//     how long learning took to return, and the memory held before the
//     stop and after it, once freed memory is given back.
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "core/learner.h"
#include "core/learning_bounds.h"
#include "server/server_options.h"
#include "tests/support/scattered_scene.h"

namespace sightline::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct Outcome {
  int ok = 0;
  double answer_s = 0.0;  // until Learn returned
  double peak_mb = 0.0;   // the child's, over its start
  double held_mb = 0.0;   // when stopped
  double after_mb = 0.0;  // once it returned and memory was given back
  char result[96] = {};
};

double RssMb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.starts_with("VmRSS:")) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}

double PeakMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

template <typename Run>
Outcome InChild(Run run) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    Outcome outcome = run();
    const ssize_t written = write(fds[1], &outcome, sizeof outcome);
    _exit(written == sizeof outcome ? 0 : 1);
  }
  close(fds[1]);
  Outcome outcome;
  if (read(fds[0], &outcome, sizeof outcome) != sizeof outcome) outcome = {};
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return outcome;
}

Outcome Limited(const std::vector<core::Snapshot>& scene, double limit_bytes) {
  return InChild([&] {
    Outcome outcome;
    const double before = RssMb();
    core::LearnOptions options;
    options.max_memory_bytes = limit_bytes;
    const auto start = Clock::now();
    const core::LearnResult learned = core::Learn("scattered", scene, options);
    outcome.answer_s = std::chrono::duration<double>(Clock::now() - start).count();
    outcome.ok = learned.ok();
    outcome.peak_mb = PeakMb() - before;
    std::snprintf(outcome.result, sizeof outcome.result, "%s",
                  learned.ok() ? learned.summary.termination.c_str()
                  : learned.error().reason == core::LearnError::Reason::kOverLimit
                      ? "refused: over the memory limit"
                      : learned.error().message.substr(0, 90).c_str());
    return outcome;
  });
}

Outcome Stopped(const std::vector<core::Snapshot>& scene, double stop_after_s) {
  return InChild([&] {
    Outcome outcome;
    std::stop_source stop;
    core::LearnOptions options;
    options.stop = stop.get_token();
    Clock::time_point stopped;
    std::jthread stopper([&] {
      std::this_thread::sleep_for(std::chrono::duration<double>(stop_after_s));
      outcome.held_mb = RssMb();
      stopped = Clock::now();
      stop.request_stop();
    });
    const core::LearnResult learned = core::Learn("scattered", scene, options);
    const auto returned = Clock::now();
    stopper.join();
    outcome.answer_s = std::chrono::duration<double>(returned - stopped).count();
    outcome.ok = learned.ok();
    malloc_trim(0);
    outcome.after_mb = RssMb();
    std::snprintf(outcome.result, sizeof outcome.result, "%s", learned.summary.termination.c_str());
    return outcome;
  });
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  using namespace sightline;
  std::vector<int> objects = {30, 100, 300, 1000};
  int snapshots = 30;
  double stop_after_s = 2.0;
  const int default_mb = server::ServerOptions{}.learn_memory_mb;
  int limit_mb = default_mb;
  CLI::App app{"What a scattered category costs a learning job, and how fast it stops"};
  app.add_option("--objects", objects, "objects per category (repeatable)");
  app.add_option("--snapshots", snapshots, "snapshots per category");
  app.add_option("--stop-after", stop_after_s, "seconds before the unlimited run is stopped");
  app.add_option("--limit-mb", limit_mb, "the memory limit (--learn-memory-mb)");
  CLI11_PARSE(app, argc, argv);

  std::printf(
      "| objects x snapshots | estimate | limit %d MB: answer | after | peak | "
      "no limit, stopped at %.0f s: held | back to | stopped within |\n",
      limit_mb, stop_after_s);
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|\n");
  for (const int n : objects) {
    const std::vector<core::Snapshot> scene = testing::ScatteredScene(n, snapshots);
    const core::Tracks tracks = core::MakeTracks(scene);
    const core::LearnOptions defaults;
    const double estimate =
        core::EstimateLearning(tracks, core::Thinned(tracks, defaults.selection.max_snapshots),
                               defaults)
            .bytes;
    const bench::Outcome limited = bench::Limited(scene, limit_mb * 1e6);
    const bench::Outcome stopped = bench::Stopped(scene, stop_after_s);
    std::printf("| %d x %d | %s | %s | %.2f s | %.0f MB | %.0f MB | %.0f MB | %.3f s |\n", n,
                snapshots, core::FormatBytes(estimate).c_str(), limited.result, limited.answer_s,
                limited.peak_mb, stopped.held_mb, stopped.after_mb, stopped.answer_s);
    std::fflush(stdout);
  }
}
