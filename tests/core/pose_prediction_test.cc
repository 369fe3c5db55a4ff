#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "core/learner.h"
#include "core/pose_prediction/pose_predictor.h"
#include "core/scene_recognizer.h"
#include "tests/core/synthetic_scene.h"

namespace sightline::core {
namespace {

using testing::Jittered;
using testing::Object;

const std::vector<ObjectObservation> kLayout = {
    Object("Plate", {0, 0, 0}), Object("Knife", {0.2, 0, 0}, 0.3), Object("Fork", {-0.2, 0, 0}),
    Object("Cup", {0.25, 0.2, 0}, 1.0)};

SceneRecognizer Learned(TopologyStrategy strategy, double jitter = 0.002) {
  LearnOptions options;
  options.strategy = strategy;
  LearnResult r = Learn("setting", Jittered(kLayout, 10, jitter), options);
  EXPECT_TRUE(r.ok());
  return SceneRecognizer(std::move(r.model()));
}

std::vector<ObjectObservation> Without(const std::vector<std::string>& types) {
  std::vector<ObjectObservation> kept;
  for (const ObjectObservation& o : kLayout)
    if (std::find(types.begin(), types.end(), o.type) == types.end()) kept.push_back(o);
  return kept;
}

// Recognizes `found` and predicts from the best instance.
std::vector<PredictedPose> Predict(const SceneRecognizer& recognizer,
                                   const std::vector<ObjectObservation>& found,
                                   const PredictionOptions& options = {},
                                   PredictionSummary* summary = nullptr) {
  const auto instances = recognizer.Recognize(found);
  EXPECT_FALSE(instances.empty());
  std::vector<PredictionSource> sources;
  for (const SceneInstance& instance : instances)
    sources.push_back({&recognizer.model(), instance});
  return PredictPoses(sources, found, options, summary);
}

// A type whose object is not the root's reference: predicting the reference
// itself needs no relation (its pose is the instance's).
std::string NotTheReference(const SceneRecognizer& recognizer) {
  const SceneModel& model = recognizer.model();
  return model.objects[(model.isms[0].reference_object + 1) % model.objects.size()].type;
}

const ObjectObservation& Truth(const std::string& type) {
  return *std::find_if(kLayout.begin(), kLayout.end(),
                       [&](const ObjectObservation& o) { return o.type == type; });
}

TEST(PosePrediction, PredictsTheMissingObjectWhereItWasDemonstrated) {
  for (auto strategy : {TopologyStrategy::kStar, TopologyStrategy::kComplete}) {
    const SceneRecognizer recognizer = Learned(strategy);
    const auto poses = Predict(recognizer, Without({"Cup"}));
    ASSERT_EQ(poses.size(), 1000u) << ToString(strategy);
    const Eigen::Isometry3d& truth = Truth("Cup").pose;
    for (const PredictedPose& p : poses) {
      EXPECT_EQ(p.type, "Cup");
      EXPECT_EQ(p.id, "1");
      EXPECT_EQ(p.instance, 0);
      // Demonstrations jitter by 2 mm per axis; chained relations by twice that.
      EXPECT_LT((p.T_world_object.translation() - truth.translation()).norm(), 0.012);
      EXPECT_LT(Eigen::AngleAxisd(truth.linear().transpose() * p.T_world_object.linear()).angle(),
                1e-6);
    }
  }
}

TEST(PosePrediction, FollowsTheSceneWhenItIsMovedAndTurned) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar);
  const Eigen::Isometry3d move =
      Eigen::Translation3d(1.0, -2.0, 0.5) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  std::vector<ObjectObservation> found = Without({"Knife"});
  for (ObjectObservation& o : found) o.pose = move * o.pose;
  const auto poses = Predict(recognizer, found);
  ASSERT_FALSE(poses.empty());
  const Eigen::Isometry3d truth = move * Truth("Knife").pose;
  for (const PredictedPose& p : poses)
    EXPECT_LT((p.T_world_object.translation() - truth.translation()).norm(), 0.012);
}

TEST(PosePrediction, SplitsTheBudgetEvenlyOverTheMissingObjects) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar);
  PredictionOptions options;
  options.pose_budget = 301;
  PredictionSummary summary;
  const auto poses = Predict(recognizer, Without({"Cup", "Fork"}), options, &summary);
  std::map<std::string, int> per_type;
  for (const PredictedPose& p : poses) ++per_type[p.type];
  EXPECT_EQ(poses.size(), 301u);
  ASSERT_EQ(per_type.size(), 2u);
  EXPECT_LE(std::abs(per_type["Cup"] - per_type["Fork"]), 1);
  EXPECT_EQ(summary.instances_drawn, 1);
  EXPECT_EQ(summary.missing_objects, 2);
}

TEST(PosePrediction, NeverPredictsAFoundObject) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar);
  std::vector<ObjectObservation> found = Without({"Cup"});
  const auto instances = recognizer.Recognize(found);
  ASSERT_FALSE(instances.empty());
  // The cup is seen far from its place: recognition leaves it out of the
  // instance, but it is found, so nobody should look for it again.
  ObjectObservation far_cup = Truth("Cup");
  far_cup.pose.translation() += Eigen::Vector3d(3, 0, 0);
  found.push_back(far_cup);
  const auto poses = PredictPoses({{&recognizer.model(), instances[0]}}, found, {});
  EXPECT_TRUE(poses.empty());
  // An observation without id stands for any object of its type.
  found.back().id = "";
  EXPECT_TRUE(PredictPoses({{&recognizer.model(), instances[0]}}, found, {}).empty());
  found.back().type = "Saucer";
  EXPECT_EQ(PredictPoses({{&recognizer.model(), instances[0]}}, found, {}).size(), 1000u);
}

TEST(PosePrediction, CompleteScenesAndUnconfidentSourcesPredictNothing) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar);
  const auto complete = recognizer.Recognize(kLayout);
  ASSERT_FALSE(complete.empty());
  EXPECT_TRUE(PredictPoses({{&recognizer.model(), complete[0]}}, kLayout, {}).empty());

  auto partial = recognizer.Recognize(Without({"Cup"}));
  ASSERT_FALSE(partial.empty());
  partial[0].confidence = 0.0;
  PredictionSummary summary{7, 7};
  EXPECT_TRUE(PredictPoses({{&recognizer.model(), partial[0]}}, {}, {}, &summary).empty());
  EXPECT_EQ(summary.instances_drawn, 0);
  EXPECT_TRUE(PredictPoses({{nullptr, partial[0]}}, {}, {}).empty());
  EXPECT_TRUE(PredictPoses({}, {}, {}).empty());
}

TEST(PosePrediction, SameSeedSamePosesOtherSeedOtherPoses) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar, 0.02);
  const auto found = Without({NotTheReference(recognizer)});
  PredictionOptions options;
  const auto a = Predict(recognizer, found, options);
  const auto b = Predict(recognizer, found, options);
  options.seed = 2;
  const auto c = Predict(recognizer, found, options);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  int differing = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].T_world_object.isApprox(b[i].T_world_object, 0.0));
    differing += a[i].T_world_object.isApprox(c[i].T_world_object) ? 0 : 1;
  }
  EXPECT_GT(differing, 100);
}

// The predictions spread as the demonstrations did: the relations are drawn,
// not averaged.
TEST(PosePrediction, SpreadsLikeTheDemonstrations) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar, 0.02);
  const auto poses = Predict(recognizer, Without({NotTheReference(recognizer)}));
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const PredictedPose& p : poses) {
    lo = lo.cwiseMin(p.T_world_object.translation().head<2>());
    hi = hi.cwiseMax(p.T_world_object.translation().head<2>());
  }
  // Objects jitter by up to 2 cm per axis, so one relation spans up to 8 cm;
  // a frame placed by another object chains two.
  const Eigen::Vector2d spread = hi - lo;
  EXPECT_GT(spread.minCoeff(), 0.01);
  EXPECT_LT(spread.maxCoeff(), 0.16);
}

TEST(PosePrediction, DrawsInstancesInProportionToConfidence) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar);
  auto instances = recognizer.Recognize(Without({"Cup"}));
  ASSERT_FALSE(instances.empty());
  SceneInstance strong = instances[0];
  SceneInstance weak = instances[0];
  strong.confidence = 0.9;
  weak.confidence = 0.1;
  PredictionOptions options;
  options.draws = 1000;
  PredictionSummary summary;
  const auto poses = PredictPoses({{&recognizer.model(), strong}, {&recognizer.model(), weak}}, {},
                                  options, &summary);
  ASSERT_EQ(poses.size(), 1000u);
  const auto from_strong = std::count_if(poses.begin(), poses.end(),
                                         [](const PredictedPose& p) { return p.instance == 0; });
  EXPECT_GT(from_strong, 850);
  EXPECT_LT(from_strong, 950);
  EXPECT_EQ(summary.instances_drawn, 2);
  for (const PredictedPose& p : poses) EXPECT_DOUBLE_EQ(p.weight, p.instance == 0 ? 0.9 : 0.1);
}

}  // namespace
}  // namespace sightline::core
