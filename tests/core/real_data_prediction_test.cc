// Pose prediction on the demonstrations recorded on the real robot
// (../shared/data): the prediction acceptance of the active-search issue.
// A snapshot with one object taken out is recognized, and the removed
// object is predicted; the original's figures are in bench/RESULTS.md.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

#include "core/learner.h"
#include "tests/support/prediction_accuracy.h"
#include "tests/support/real_data.h"
#include "tests/support/scene_data.h"

namespace sightline::core {
namespace {

using testing::LoadCategories;
using testing::LoadObjectDatabase;
using testing::MeasurePredictionAccuracy;
using testing::PredictionAccuracy;

// The sanitizer pass (SIGHTLINE_REAL_DATA_STRIDE > 1) runs ten times slower.
int Stride() {
  const char* env = std::getenv("SIGHTLINE_REAL_DATA_STRIDE");
  return env == nullptr ? 1 : std::max(1, static_cast<int>(std::strtol(env, nullptr, 10)));
}

SceneRecognizer LearnStory1(const std::filesystem::path& dir, const std::string& category,
                            TopologyStrategy strategy) {
  auto categories = LoadCategories(dir / "demonstrations" / "story_1.json");
  LearnOptions options;
  options.strategy = strategy;
  options.symmetries = LoadObjectDatabase(dir / "env" / "object_database.json");
  // An evaluation budget, not a clock: the same model on any machine.
  options.selection.optimizer.time_budget_s = 0;
  options.selection.evaluator.threads = 2;
  LearnResult learned = Learn(category, categories.at(category).snapshots, options);
  EXPECT_TRUE(learned.ok()) << (learned.ok() ? "" : learned.error().message);
  return SceneRecognizer(std::move(learned.model()));
}

void ExpectAccurate(const PredictionAccuracy& accuracy, const std::string& what) {
  ASSERT_FALSE(accuracy.cases.empty());
  int worst_poses = 1 << 30;
  for (const auto& c : accuracy.cases) {
    EXPECT_TRUE(c.only_missing) << what << " snapshot " << c.snapshot << " removed " << c.removed;
    worst_poses = std::min(worst_poses, c.poses);
  }
  std::cout << what << ": " << accuracy.cases.size() << " cases, within 5 cm and 15 deg "
            << 100.0 * accuracy.HitRate() << " %, median of medians "
            << 100.0 * accuracy.MedianOfMedians() << " cm, fewest predictions " << worst_poses
            << "\n";
  EXPECT_GE(accuracy.HitRate(), 0.90) << what;
  EXPECT_LT(accuracy.MedianOfMedians(), 0.20) << what;
}

// The original's own case: gedeck, every 5th snapshot, each object removed
// in turn, with the model our default learning (topology selection) makes.
TEST(PosePredictionOnRealData, GedeckWithTheDefaultModel) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const bool sanitized = Stride() > 1;
  const SceneRecognizer recognizer = LearnStory1(
      dir, "gedeck", sanitized ? TopologyStrategy::kStar : TopologyStrategy::kOptimized);
  auto snapshots = LoadCategories(dir / "demonstrations" / "story_1.json").at("gedeck").snapshots;
  const PredictionAccuracy accuracy =
      MeasurePredictionAccuracy(recognizer, snapshots, 5 * Stride(), PredictionOptions{});
  if (!sanitized) {
    EXPECT_EQ(accuracy.cases.size(), 184u);  // as the original counted
  }
  ExpectAccurate(accuracy, "gedeck");
}

// Every story_1 category with its star model (cheap to learn; the default
// models of all four are measured in bench/RESULTS.md).
TEST(PosePredictionOnRealData, EveryStory1CategoryWithAStar) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  for (const std::string category : {"Gedeck_Ende", "gedeck", "Gedeck_Schrank_2", "Spuelkorb_3"}) {
    const SceneRecognizer recognizer = LearnStory1(dir, category, TopologyStrategy::kStar);
    auto snapshots = LoadCategories(dir / "demonstrations" / "story_1.json").at(category).snapshots;
    ExpectAccurate(MeasurePredictionAccuracy(recognizer, snapshots, 10 * Stride(), {}), category);
  }
}

// Demonstrations do not always show every object: what a snapshot lacks is
// predicted, nothing else, and a snapshot showing all predicts nothing.
TEST(PosePredictionOnRealData, PredictsOnlyWhatTheSnapshotLacks) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  const SceneRecognizer recognizer = LearnStory1(dir, "gedeck", TopologyStrategy::kStar);
  auto snapshots = LoadCategories(dir / "demonstrations" / "story_1.json").at("gedeck").snapshots;
  int complete = 0;
  for (size_t s = 0; s < snapshots.size(); s += 5) {
    const std::vector<ObjectObservation>& objects = snapshots[s].objects;
    std::vector<PredictionSource> sources;
    for (SceneInstance& instance : recognizer.Recognize(objects))
      sources.push_back({&recognizer.model(), std::move(instance)});
    ASSERT_FALSE(sources.empty());
    const auto poses = PredictPoses(sources, objects, {});
    for (const PredictedPose& p : poses) {
      EXPECT_TRUE(std::none_of(
          objects.begin(), objects.end(),
          [&](const ObjectObservation& o) { return o.type == p.type && o.id == p.id; }))
          << "snapshot " << s << " predicts " << p.type << " " << p.id;
    }
    if (objects.size() == recognizer.model().objects.size()) {
      ++complete;
      EXPECT_TRUE(poses.empty()) << "snapshot " << s;
    }
  }
  EXPECT_GT(complete, 0);
}

}  // namespace
}  // namespace sightline::core
