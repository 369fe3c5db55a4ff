// Learning has a bound in memory (refused up front from an estimate) and in
// time (the budget and a stop request are asked inside every loop).

#include "core/learning_bounds.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iostream>
#include <stop_token>
#include <string>
#include <thread>

#include "core/learner.h"
#include "tests/support/sanitizers.h"
#include "tests/support/scattered_scene.h"

namespace sightline::core {
namespace {

double RssKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.starts_with("VmRSS:")) return std::stod(line.substr(6));
  }
  return 0.0;
}

// What learning `snapshots` with `options` adds to a fresh child process's
// peak, in bytes; the child stops once the search starts, past the stages
// that hold the most.
double MeasuredPeakBytes(const std::vector<Snapshot>& snapshots, LearnOptions options) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return -1.0;
  const pid_t child = fork();
  if (child == 0) {
    close(pipe_fds[0]);
    const double before_kb = RssKb();
    options.observer = [](const SelectionProgress& p) { return p.stage != "search"; };
    Learn("scattered", snapshots, options);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double grown = (static_cast<double>(usage.ru_maxrss) - before_kb) * 1024.0;
    const ssize_t written = write(pipe_fds[1], &grown, sizeof grown);
    _exit(written == sizeof grown ? 0 : 1);
  }
  close(pipe_fds[1]);
  double grown = -1.0;
  if (read(pipe_fds[0], &grown, sizeof grown) != sizeof grown) grown = -1.0;
  close(pipe_fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return grown;
}

TEST(LearningBounds, TheEstimateBoundsWhatTopologySelectionHoldsWithoutOverstatingItMuch) {
  if (testing::kUnderAsan) GTEST_SKIP() << "ASan's own heap makes the figures meaningless";
  // One evaluation thread: the child of a fork cannot use the parent's helpers.
  LearnOptions options;
  options.selection.optimizer.time_budget_s = 600;
  // Many pairs with few poses each; few pairs with many poses each.
  for (const auto& [objects, snapshots] : {std::pair{40, 15}, std::pair{8, 400}}) {
    const std::vector<Snapshot> scene = testing::ScatteredScene(objects, snapshots);
    const Tracks tracks = MakeTracks(scene);
    const double estimate =
        EstimateLearning(tracks, Thinned(tracks, options.selection.max_snapshots), options).bytes;
    const double measured = MeasuredPeakBytes(scene, options);
    ASSERT_GT(measured, 0.0) << objects << " objects";
    EXPECT_GE(estimate, measured) << objects << " objects, " << snapshots << " snapshots";
    std::cout << objects << " objects, " << snapshots << " snapshots: estimated "
              << FormatBytes(estimate) << ", measured " << FormatBytes(measured) << "\n";
    EXPECT_LT(estimate, 4.0 * measured) << objects << " objects, " << snapshots << " snapshots";
  }
}

TEST(LearningBounds, GrowsWithPairsForTopologySelectionAndWithObjectsForAStar) {
  const Tracks small = MakeTracks(testing::ScatteredScene(20, 10));
  const Tracks large = MakeTracks(testing::ScatteredScene(160, 10));
  LearnOptions optimized;
  LearnOptions star;
  star.strategy = TopologyStrategy::kStar;
  const double optimized_ratio = EstimateLearning(large, large, optimized).bytes /
                                 EstimateLearning(small, small, optimized).bytes;
  const double star_ratio =
      EstimateLearning(large, {}, star).bytes / EstimateLearning(small, {}, star).bytes;
  EXPECT_GT(optimized_ratio, 20.0);  // pairs: 12720 / 190
  EXPECT_LT(star_ratio, 10.0);       // objects: 160 / 20
  EXPECT_EQ(EstimateLearning(large, large, optimized).stage, "topology selection");
  EXPECT_EQ(EstimateLearning(large, {}, star).stage, "model");
}

TEST(LearningBounds, ACategoryOverTheLimitIsRefusedBeforeAnyStageStarts) {
  LearnOptions options;
  options.max_memory_bytes = 50e6;
  bool any_stage = false;
  options.observer = [&](const SelectionProgress&) { return any_stage = true; };
  const LearnResult result = Learn("crowd", testing::ScatteredScene(300, 5), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().reason, LearnError::Reason::kOverLimit);
  EXPECT_EQ(result.error().field, "snapshots");
  EXPECT_NE(result.error().message.find("300 objects in 5 snapshots"), std::string::npos)
      << result.error().message;
  EXPECT_NE(result.error().message.find("limit of 50 MB"), std::string::npos)
      << result.error().message;
  EXPECT_FALSE(any_stage);
  // A star of the same objects fits.
  options.strategy = TopologyStrategy::kStar;
  EXPECT_TRUE(Learn("crowd", testing::ScatteredScene(300, 5), options).ok());
}

TEST(LearningBounds, AStopRequestedInAnyStageEndsLearningCancelledWithoutAModel) {
  const std::vector<Snapshot> scene = testing::ScatteredScene(12, 8);
  for (const std::string stage : {"test set", "bounds", "search", "validation"}) {
    std::stop_source stop;
    LearnOptions options;
    options.stop = stop.get_token();
    // Small test sets: every stage comes soon.
    options.selection.test_set.invalid_target = 100;
    options.selection.test_set.valid_target = 10;
    options.selection.test_set.max_draws = 500;
    // Asked, not answered: the stop itself must end the stage.
    options.observer = [&](const SelectionProgress& p) {
      if (p.stage == stage) stop.request_stop();
      return true;
    };
    const LearnResult result = Learn("scattered", scene, options);
    ASSERT_FALSE(result.ok()) << stage;
    EXPECT_EQ(result.error().reason, LearnError::Reason::kCancelled) << stage;
    EXPECT_EQ(result.summary.termination, "cancelled") << stage;
  }
}

TEST(LearningBounds, AStopFromAnotherThreadEndsALongStageWithinItsLoops) {
  // 150 objects: building the pair recognizers and the test set takes
  // tens of seconds, of which the stop comes 0.2 s into the first.
  const std::vector<Snapshot> scene = testing::ScatteredScene(150, 10);
  std::stop_source stop;
  LearnOptions options;
  options.stop = stop.get_token();
  options.selection.optimizer.time_budget_s = 600;
  std::string last_stage;
  options.observer = [&](const SelectionProgress& p) {
    last_stage = p.stage;
    return true;
  };
  std::jthread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop.request_stop();
  });
  const LearnResult result = Learn("scattered", scene, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().reason, LearnError::Reason::kCancelled);
  EXPECT_EQ(last_stage, "test set");  // it never got further
}

TEST(LearningBounds, ABudgetSpentBeforeATopologyIsChosenFailsNamingTheBudget) {
  LearnOptions options;
  options.selection.optimizer.time_budget_s = 0.3;
  const LearnResult result = Learn("scattered", testing::ScatteredScene(150, 10), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().reason, LearnError::Reason::kOutOfTime);
  EXPECT_EQ(result.error().field, "time_budget_s");
  EXPECT_NE(result.error().message.find("test set stage"), std::string::npos)
      << result.error().message;
}

TEST(LearningBounds, TheHeuristicTrainerStopsWhenAsked) {
  std::stop_source stop;
  stop.request_stop();
  LearnOptions options;
  options.strategy = TopologyStrategy::kHeuristic;
  options.stop = stop.get_token();
  const LearnResult result = Learn("scattered", testing::ScatteredScene(30, 10), options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().reason, LearnError::Reason::kCancelled);
}

TEST(LearningBounds, LoadingGrowsWithSnapshotsTimesObjects) {
  EXPECT_DOUBLE_EQ(LoadingBytes(2000, 10), 2 * LoadingBytes(1000, 10));
  EXPECT_DOUBLE_EQ(LoadingBytes(1000, 20), 2 * LoadingBytes(1000, 10));
  EXPECT_GT(LoadingBytes(100000, 1000), 1e10);  // what every upload limit allows
}

}  // namespace
}  // namespace sightline::core
