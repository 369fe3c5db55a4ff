#include "core/scene_recognizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include "core/learner.h"
#include "core/tolerance.h"
#include "tests/core/synthetic_scene.h"
#include "tests/support/perturbation.h"

namespace sightline::core {
namespace {

using testing::Jittered;
using testing::Object;

const std::vector<ObjectObservation> kLayout = {
    Object("Plate", {0, 0, 0}), Object("Knife", {0.2, 0, 0}), Object("Fork", {-0.2, 0, 0}),
    Object("Cup", {0.25, 0.2, 0})};

SceneRecognizer Learned(TopologyStrategy strategy,
                        std::vector<Snapshot> snapshots = Jittered(kLayout, 10, 0.002)) {
  LearnOptions options;
  options.strategy = strategy;
  LearnResult r = Learn("setting", snapshots, options);
  EXPECT_TRUE(r.ok());
  return SceneRecognizer(std::move(r.model()));
}

// The original's fixed tolerances: bin size (metres) and angle (degrees).
RecognitionParameters Fixed(double bin_size, double max_angle_deg) {
  RecognitionParameters parameters;
  parameters.bin_size = bin_size;
  parameters.max_angle_deg = max_angle_deg;
  return parameters;
}

RecognitionParameters Declaring(double position_m, double angle_deg) {
  RecognitionParameters parameters;
  parameters.detector_noise = {position_m, angle_deg};
  return parameters;
}

SceneRecognizer LearnedStar(const std::vector<Snapshot>& snapshots,
                            const RecognitionParameters& parameters) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kStar;
  options.parameters = parameters;
  LearnResult r = Learn("setting", snapshots, options);
  EXPECT_TRUE(r.ok());
  return SceneRecognizer(std::move(r.model()));
}

double Best(const SceneRecognizer& recognizer, const std::vector<ObjectObservation>& objects) {
  const auto instances = recognizer.Recognize(objects);
  return instances.empty() ? 0.0 : instances.front().confidence;
}

TEST(SceneRecognizer, PerfectConfigurationIsFullyConfident) {
  for (auto strategy : {TopologyStrategy::kStar, TopologyStrategy::kComplete}) {
    const SceneRecognizer recognizer = Learned(strategy);
    const auto instances = recognizer.Recognize(kLayout);
    ASSERT_EQ(instances.size(), 1u);
    EXPECT_DOUBLE_EQ(instances[0].confidence, 1.0);
    EXPECT_DOUBLE_EQ(instances[0].coverage, 1.0);
    EXPECT_TRUE(instances[0].missing.empty());
  }
}

TEST(SceneRecognizer, OneOfFourObjectsMissingInAStarCostsAQuarter) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar);
  std::vector<ObjectObservation> three(kLayout.begin(), kLayout.end() - 1);
  const auto instances = recognizer.Recognize(three);
  ASSERT_FALSE(instances.empty());
  EXPECT_DOUBLE_EQ(instances[0].confidence, 0.75);
  ASSERT_EQ(instances[0].missing.size(), 1u);
  EXPECT_EQ(recognizer.model().objects[instances[0].missing[0]].type, "Cup");
}

// Issue 17: confidence was the share of leaf slots, which a complete or
// chain tree spreads unevenly over the objects (the last object of a chain
// fills the most), so dropping one object cost 3 % or 24 % depending on
// which. Now a correctly placed subset scores the share of objects present
// in every topology, and asking for a least confidence skips only what
// cannot reach it.
TEST(SceneRecognizer, ACorrectlyPlacedSubsetScoresTheShareOfObjectsPresentInEveryTopology) {
  LearnOptions chain;
  chain.strategy = TopologyStrategy::kExplicit;
  chain.relations = {{{"Fork", "1"}, {"Plate", "1"}},
                     {{"Plate", "1"}, {"Knife", "1"}},
                     {{"Knife", "1"}, {"Cup", "1"}}};
  LearnResult chained = Learn("setting", Jittered(kLayout, 10, 0.002), chain);
  ASSERT_TRUE(chained.ok());
  std::vector<SceneRecognizer> recognizers;
  recognizers.push_back(Learned(TopologyStrategy::kStar));
  recognizers.push_back(Learned(TopologyStrategy::kComplete));
  recognizers.emplace_back(std::move(chained.model()));
  for (const SceneRecognizer& recognizer : recognizers) {
    SCOPED_TRACE(std::to_string(recognizer.model().isms.size()) + " ISMs");
    for (unsigned subset = 1; subset < (1u << kLayout.size()); ++subset) {
      std::vector<ObjectObservation> present;
      for (size_t i = 0; i < kLayout.size(); ++i) {
        if (subset >> i & 1) present.push_back(kLayout[i]);
      }
      const double share = static_cast<double>(present.size()) / kLayout.size();
      EXPECT_NEAR(Best(recognizer, present), share, 1e-12) << "subset " << subset;
      for (double least : {0.5, 0.75, 1.0}) {
        RecognitionOptions options;
        options.min_confidence = least;
        const auto instances = recognizer.Recognize(present, options);
        EXPECT_EQ(!instances.empty(), share >= least - 1e-12)
            << "subset " << subset << " at least " << least;
        if (!instances.empty()) {
          EXPECT_NEAR(instances[0].confidence, share, 1e-12);
        }
      }
    }
  }
}

// The same where the demonstrations vary and the arrangements are new: an
// ISM whose reference object is missing places its members around one
// vote's guess of the reference, up to the tolerance off, so a correctly
// placed member can miss it; such an ISM judges no object, and its slots
// neither count nor cost. (On the recordings a slot was lost so on 55 % of
// the original's gedeck drop_half queries: OptimizedOnRealData checks
// those.)
// kLayout with each object moved up to `jitter` and turned up to `degrees`
// about the vertical.
std::vector<Snapshot> Varied(int count, double jitter, double degrees, unsigned seed) {
  std::vector<Snapshot> snapshots = Jittered(kLayout, count, jitter, seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> turn(-degrees, degrees);
  for (Snapshot& snapshot : snapshots) {
    for (ObjectObservation& o : snapshot.objects) {
      o.pose.linear() =
          Eigen::AngleAxisd(turn(rng) * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
              .toRotationMatrix() *
          o.pose.linear();
    }
  }
  return snapshots;
}

TEST(SceneRecognizer, ASubsetOfAVaryingArrangementScoresItsShareInEveryTopology) {
  const std::vector<Snapshot> demonstrations = Varied(20, 0.03, 12, 3);
  std::vector<SceneRecognizer> recognizers;
  for (auto strategy : {TopologyStrategy::kComplete, TopologyStrategy::kExplicit}) {
    LearnOptions options;
    options.strategy = strategy;
    options.relations = {{{"Fork", "1"}, {"Plate", "1"}},
                         {{"Plate", "1"}, {"Knife", "1"}},
                         {{"Knife", "1"}, {"Cup", "1"}}};
    LearnResult learned = Learn("setting", demonstrations, options);
    ASSERT_TRUE(learned.ok());
    recognizers.emplace_back(std::move(learned.model()));
  }
  // Arrangements the demonstrations did not hold, each accepted in full.
  const std::vector<Snapshot> arrangements = Varied(40, 0.03, 12, 9);
  int judged = 0;
  for (const SceneRecognizer& recognizer : recognizers) {
    SCOPED_TRACE(std::to_string(recognizer.model().isms.size()) + " ISMs");
    for (size_t t = 0; t < arrangements.size(); ++t) {
      const auto& full = arrangements[t].objects;
      if (Best(recognizer, full) < 1.0) continue;
      ++judged;
      for (unsigned subset = 1; subset < (1u << full.size()); ++subset) {
        std::vector<ObjectObservation> present;
        for (size_t i = 0; i < full.size(); ++i) {
          if (subset >> i & 1) present.push_back(full[i]);
        }
        const auto instances = recognizer.Recognize(present);
        ASSERT_FALSE(instances.empty());
        EXPECT_NEAR(instances[0].confidence, static_cast<double>(present.size()) / full.size(),
                    1e-12)
            << "arrangement " << t << " subset " << subset;
        EXPECT_EQ(instances[0].missing.size(), full.size() - present.size());
      }
    }
  }
  EXPECT_GT(judged, 20);
}

// Where the reference object was seen, every member is judged against it,
// not against a vote's guess of it: a turned reference turns the places its
// relations give the others. Here the root's reference is turned in place;
// 3° moves the places of objects up to 1 m away by at most 5 cm (within the
// 8.7 cm tolerance), 20° moves those 0.5 m away by 17 cm. A hypothesis from
// another object's vote would explain all three at 20° too, each within the
// tolerance of the guess, which is how deep trees accepted more than their
// relations allow.
TEST(SceneRecognizer, MembersAreJudgedAgainstTheReferenceObjectAsSeen) {
  const std::vector<ObjectObservation> layout = {
      Object("Plate", {0, 0, 0}), Object("Knife", {0.5, 0, 0}), Object("Fork", {-0.5, 0, 0})};
  for (TopologyStrategy strategy : {TopologyStrategy::kStar, TopologyStrategy::kComplete}) {
    const SceneRecognizer recognizer = Learned(strategy, Jittered(layout, 3, 0.0));
    const std::string center =
        recognizer.model().objects[recognizer.model().isms[0].reference_object].type;
    for (double degrees : {3.0, 20.0}) {
      SCOPED_TRACE(std::to_string(recognizer.model().isms.size()) + " ISMs, turned " +
                   std::to_string(degrees));
      auto turned = layout;
      Eigen::Isometry3d seen = Eigen::Isometry3d::Identity();
      for (auto& object : turned) {
        if (object.type != center) continue;
        object.pose.linear() =
            Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())
                .toRotationMatrix();
        seen = object.pose;
      }
      const auto instances = recognizer.Recognize(turned);
      ASSERT_FALSE(instances.empty());
      if (degrees < 10.0) {
        EXPECT_DOUBLE_EQ(instances[0].confidence, 1.0);
        EXPECT_TRUE(instances[0].reference_pose.isApprox(seen, 1e-12))
            << instances[0].reference_pose.matrix();
      } else {
        EXPECT_LT(instances[0].confidence, 1.0);
      }
    }
  }
}

// A plate and a cup are symmetric about their vertical axes, so the frame
// of a sub-scene around the plate takes its spin from where the cup stands.
// The parent relates the knife to the plate only: the cup moved around the
// plate (its own relation to the plate still a demonstrated one) must not
// cost the knife-plate relation, as it did when the parent compared the
// sub-scene's spin.
TEST(SceneRecognizer, ASymmetricSubSceneIsJudgedByWhatItsReferenceShows) {
  const std::vector<ObjectObservation> layout = {
      Object("Plate", {0, 0, 0}), Object("Knife", {0.2, 0, 0}), Object("Fork", {-0.2, 0, 0}),
      Object("Spoon", {0.3, 0, 0}), Object("Cup", {0.25, 0.2, 0})};
  LearnOptions options;
  options.strategy = TopologyStrategy::kExplicit;
  options.symmetries["Plate"] = {Symmetry::kAxial, Eigen::Vector3d::UnitZ()};
  options.symmetries["Cup"] = {Symmetry::kAxial, Eigen::Vector3d::UnitZ()};
  options.relations = {{{"Knife", "1"}, {"Fork", "1"}},
                       {{"Knife", "1"}, {"Spoon", "1"}},
                       {{"Knife", "1"}, {"Plate", "1"}},
                       {{"Plate", "1"}, {"Cup", "1"}}};
  LearnResult learned = Learn("setting", Jittered(layout, 10, 0.002), options);
  ASSERT_TRUE(learned.ok());
  const SceneModel& model = learned.model();
  ASSERT_EQ(model.isms.size(), 2u);
  ASSERT_EQ(model.objects[model.isms[1].reference_object].type, "Plate");
  const SceneRecognizer recognizer(model);

  auto moved = layout;
  moved[4].pose.translation() =
      Eigen::AngleAxisd(40.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()) *
      moved[4].pose.translation();
  EXPECT_DOUBLE_EQ(Best(recognizer, moved), 1.0);
  // The spin is not compared, but the plate's place still is.
  moved[0].pose.translation().y() += 0.15;
  EXPECT_LT(Best(recognizer, moved), 1.0);
}

// The plate cannot show its turn about its vertical axis, so a knife may
// stand anywhere around it, turned with it: each relation is compared turned
// to fit where the knife is, and the knife's own orientation must still
// match that turned relation, in spin and in tilt.
TEST(SceneRecognizer, AMemberOfASymmetricReferenceIsComparedTurnedToWhereItStands) {
  const std::vector<ObjectObservation> layout = {
      Object("Plate", {0, 0, 0}), Object("Knife", {0.05, 0, 0}), Object("Fork", {0, 0.3, 0})};
  LearnOptions options;
  options.strategy = TopologyStrategy::kExplicit;
  options.symmetries["Plate"] = {Symmetry::kAxial, Eigen::Vector3d::UnitZ()};
  options.relations = {{{"Plate", "1"}, {"Knife", "1"}}, {{"Plate", "1"}, {"Fork", "1"}}};
  // The original's fixed 30 degrees, which the turns below are chosen around.
  options.parameters = Fixed(0.1, 30.0);
  LearnResult learned = Learn("setting", Jittered(layout, 10, 0.002), options);
  ASSERT_TRUE(learned.ok());
  ASSERT_EQ(learned.model().objects[learned.model().isms[0].reference_object].type, "Plate");
  const SceneRecognizer recognizer(learned.model());
  auto turn = [](double degrees, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, axis).toRotationMatrix();
  };
  // Knife and fork carried `around` degrees about the plate (which the
  // plate cannot show), then the knife turned by `spin` about the vertical
  // and tilted by `tilt` about its own x axis.
  auto placed = [&](double around, double spin, double tilt) {
    auto moved = layout;
    const Eigen::Matrix3d carried = turn(around, Eigen::Vector3d::UnitZ());
    moved[2].pose = Eigen::Isometry3d(carried) * layout[2].pose;
    moved[1].pose.translation() = carried * layout[1].pose.translation();
    moved[1].pose.linear() = turn(spin, Eigen::Vector3d::UnitZ()) * carried *
                             layout[1].pose.linear() * turn(tilt, Eigen::Vector3d::UnitX());
    return moved;
  };
  for (double around : {40.0, 135.0, -100.0}) {
    SCOPED_TRACE(around);
    EXPECT_DOUBLE_EQ(Best(recognizer, placed(around, 0, 0)), 1.0);
    EXPECT_DOUBLE_EQ(Best(recognizer, placed(around, 20, 0)), 1.0);
    EXPECT_DOUBLE_EQ(Best(recognizer, placed(around, 0, -20)), 1.0);
    EXPECT_LT(Best(recognizer, placed(around, 40, 0)), 1.0);
    EXPECT_LT(Best(recognizer, placed(around, -40, 0)), 1.0);
    EXPECT_LT(Best(recognizer, placed(around, 0, 40)), 1.0);
    EXPECT_LT(Best(recognizer, placed(around, -around, 0)), 1.0);  // moved, not turned
  }
  // The plate has one spin: the knife alone carried about it, away from
  // where the fork puts it, no longer fits.
  for (double around : {135.0, 180.0}) {
    auto moved = layout;
    moved[1].pose = Eigen::Isometry3d(turn(around, Eigen::Vector3d::UnitZ())) * layout[1].pose;
    EXPECT_LT(Best(recognizer, moved), 1.0) << around;
  }
}

// Each thread keeps its voting buffers from call to call; a call with other
// tolerances after a large one must answer as in a thread that never
// recognized anything.
TEST(SceneRecognizer, ACallAnswersAloneWhateverTheThreadRecognizedBefore) {
  const SceneRecognizer complete = Learned(TopologyStrategy::kComplete);
  auto query = kLayout;
  query[3].pose.translation().x() += 0.06;  // in a 0.1 m bin's reach, not in a 0.05 m one's
  RecognitionOptions fine;
  fine.parameters = Fixed(0.05, 10.0);
  std::vector<SceneInstance> alone;
  std::thread([&] { alone = complete.Recognize(query, fine); }).join();
  ASSERT_FALSE(alone.empty());
  EXPECT_LT(alone[0].confidence, 1.0);

  std::vector<ObjectObservation> crowd;
  for (int copy = 0; copy < 30; ++copy) {
    for (auto object : kLayout) {
      object.pose.translation().y() += copy;
      crowd.push_back(object);
    }
  }
  RecognitionOptions all;
  all.max_instances = -1;
  EXPECT_EQ(complete.Recognize(crowd, all).size(), 30u);
  EXPECT_DOUBLE_EQ(Best(complete, query), 1.0);  // the default 0.1 m bins
  const auto after = complete.Recognize(query, fine);
  ASSERT_EQ(after.size(), alone.size());
  EXPECT_EQ(after[0].confidence, alone[0].confidence);
  EXPECT_TRUE(after[0].reference_pose.isApprox(alone[0].reference_pose, 0.0));
}

// ism.md §12: with a fixed b = 0.1 an object 0.86 b off its place earns
// full credit and 0.87 b less; half as far again beyond, none.
TEST(SceneRecognizer, FixedPositionToleranceIsHalfTheBinDiagonalWithAGradedEdge) {
  const SceneRecognizer recognizer = LearnedStar(Jittered(kLayout, 3, 0.0), Fixed(0.1, 30.0));
  const int center = recognizer.model().isms[0].reference_object;
  for (size_t i = 0; i < kLayout.size(); ++i) {
    if (kLayout[i].type == recognizer.model().objects[center].type) continue;
    auto shifted = kLayout;
    shifted[i].pose.translation().z() += 0.086;
    EXPECT_DOUBLE_EQ(Best(recognizer, shifted), 1.0) << kLayout[i].type;
    shifted[i].pose.translation().z() += 0.001;
    EXPECT_GT(Best(recognizer, shifted), 0.75) << kLayout[i].type;
    EXPECT_LT(Best(recognizer, shifted), 1.0) << kLayout[i].type;
    shifted[i].pose.translation().z() += 0.05;
    EXPECT_DOUBLE_EQ(Best(recognizer, shifted), 0.75) << kLayout[i].type;
  }
}

// Derived tolerances: a member off its place by less than the inner edge of
// the rule (core/tolerance.h) at its distance earns full credit, between
// the edges the credit falls linearly, beyond the outer edge the slot is
// empty. One demonstration shows no spread.
TEST(SceneRecognizer, DerivedPositionToleranceFollowsTheDeclaredNoise) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kStar, Jittered(kLayout, 3, 0.0));
  const int center = recognizer.model().isms[0].reference_object;
  const Eigen::Vector3d origin = kLayout[static_cast<size_t>(center)].pose.translation();
  for (const double position_m : {0.005, 0.02}) {
    RecognitionOptions options;
    options.parameters = Declaring(position_m, 2.0);
    const Tolerances tolerances(*options.parameters);
    for (size_t i = 0; i < kLayout.size(); ++i) {
      if (static_cast<int>(i) == center) continue;
      SCOPED_TRACE(kLayout[i].type + " at " + std::to_string(position_m));
      auto at = [&](double shift) {
        auto shifted = kLayout;
        shifted[i].pose.translation().z() += shift;
        const auto instances = recognizer.Recognize(shifted, options);
        return instances.empty() ? 0.0 : instances.front().confidence;
      };
      // Shifted, the member is farther than it ever was demonstrated: the
      // band is that of its demonstrated distance.
      const ToleranceBand band =
          tolerances.Position((kLayout[i].pose.translation() - origin).norm(), 0.0);
      EXPECT_DOUBLE_EQ(at(0.99 * band.inner), 1.0);
      const double middle = 0.5 * (band.inner + band.outer);
      EXPECT_NEAR(at(middle), 0.75 + 0.25 * band.Credit(middle), 1e-6);
      EXPECT_GT(at(middle), 0.75);
      EXPECT_LT(at(middle), 1.0);
      EXPECT_DOUBLE_EQ(at(1.01 * band.outer), 0.75);
    }
  }
}

// The member sits 1 cm from the reference, so turning it in place barely
// moves its own vote and the orientation test alone decides: with a fixed
// 30 degrees, 29 earns full credit, 31 less, 46 (beyond half as far again)
// none.
TEST(SceneRecognizer, FixedOrientationToleranceHasAGradedEdge) {
  const std::vector<ObjectObservation> pair = {Object("Plate", {0, 0, 0}),
                                               Object("Napkin", {0.01, 0, 0})};
  const SceneRecognizer recognizer = LearnedStar(Jittered(pair, 3, 0.0), Fixed(0.1, 30.0));
  const std::string center =
      recognizer.model().objects[recognizer.model().isms[0].reference_object].type;
  const size_t member = center == "Plate" ? 1 : 0;
  auto turned_by = [&](double degrees) {
    auto turned = pair;
    turned[member].pose.linear() =
        turned[member].pose.linear() *
        Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, Eigen::Vector3d::UnitX())
            .toRotationMatrix();
    return Best(recognizer, turned);
  };
  EXPECT_DOUBLE_EQ(turned_by(29.0), 1.0);
  EXPECT_GT(turned_by(31.0), 0.5);
  EXPECT_LT(turned_by(31.0), 1.0);
  EXPECT_GT(turned_by(31.0), turned_by(40.0));
  EXPECT_DOUBLE_EQ(turned_by(46.0), 0.5);
}

TEST(SceneRecognizer, ClutterAndForeignTypesAreIgnored) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kComplete);
  auto objects = kLayout;
  for (int i = 0; i < 10; ++i)
    objects.push_back(Object("Lamp" + std::to_string(i), {0.05 * i, 0.1, 0}));
  ObjectObservation far_cup = Object("Cup", {3, 3, 0});
  far_cup.id = "";
  objects.push_back(far_cup);
  RecognitionOptions all;
  all.max_instances = -1;
  const auto instances = recognizer.Recognize(objects, all);
  ASSERT_FALSE(instances.empty());
  EXPECT_DOUBLE_EQ(instances[0].confidence, 1.0);
  for (const auto& match : instances[0].matched) EXPECT_LT(match.input_index, 4);
  for (size_t i = 1; i < instances.size(); ++i) EXPECT_LT(instances[i].confidence, 0.5);
}

// The demonstrations always have knife and fork on opposite sides of the
// plate, but the plate's relation to each alone allows either side when the
// demonstrator laid the table both ways. A star around the plate accepts
// knife and fork on the same side; the complete topology does not.
TEST(SceneRecognizer, StarAcceptsWhatTheCompleteTopologyRejects) {
  std::vector<Snapshot> snapshots = Jittered(kLayout, 6, 0.002, 1);
  auto mirrored = kLayout;
  const Eigen::Vector3d knife = mirrored[1].pose.translation();
  mirrored[1].pose.translation() = mirrored[2].pose.translation();
  mirrored[2].pose.translation() = knife;
  for (const auto& s : Jittered(mirrored, 6, 0.002, 2)) snapshots.push_back(s);
  LearnOptions star_options;
  star_options.strategy = TopologyStrategy::kStar;
  star_options.star_center = ObjectKey{"Plate", "1"};
  LearnResult star = Learn("setting", snapshots, star_options);
  ASSERT_TRUE(star.ok());
  const SceneRecognizer by_star(std::move(star.model()));
  const SceneRecognizer by_complete = Learned(TopologyStrategy::kComplete, snapshots);

  // Knife and fork both left of the plate, 6 cm apart.
  auto same_side = kLayout;
  same_side[1].pose.translation() = Eigen::Vector3d(-0.2, 0.03, 0.0);
  same_side[2].pose.translation() = Eigen::Vector3d(-0.2, -0.03, 0.0);
  EXPECT_DOUBLE_EQ(Best(by_star, same_side), 1.0);
  EXPECT_LT(Best(by_complete, same_side), 0.99);
}

TEST(SceneRecognizer, RigidMotionKeepsConfidence) {
  const SceneRecognizer recognizer = Learned(TopologyStrategy::kComplete);
  std::vector<ObjectObservation> partial(kLayout.begin() + 1, kLayout.end());
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.linear() =
      Eigen::AngleAxisd(1.0, Eigen::Vector3d(0.3, 0.5, 0.8).normalized()).toRotationMatrix();
  motion.translation() = Eigen::Vector3d(2.0, -1.0, 0.5);
  for (const auto& objects : {kLayout, partial}) {
    auto moved = objects;
    for (auto& o : moved) o.pose = motion * o.pose;
    EXPECT_NEAR(Best(recognizer, moved), Best(recognizer, objects), 1e-12);
  }
}

// A recording that holds each of three arrangements for a third of its
// frames, every frame under a marker detector's noise (1 cm, 2 degrees).
std::vector<Snapshot> Recording(const std::vector<std::vector<ObjectObservation>>& arrangements,
                                int frames) {
  std::mt19937 rng(3);
  std::vector<Snapshot> snapshots;
  for (int f = 0; f < frames; ++f) {
    snapshots.push_back({sightline::testing::WithDetectorNoise(
        arrangements[f * arrangements.size() / frames], 0.01, 2.0, rng)});
  }
  return snapshots;
}

TEST(SceneRecognizer, ALongRecordingOfFewArrangementsCostsWhatAShortOneDoes) {
  std::vector<std::vector<ObjectObservation>> arrangements = {kLayout, kLayout, kLayout};
  arrangements[1][3].pose.translation() += Eigen::Vector3d(0.15, 0.0, 0.0);  // the cup moved
  arrangements[2][1].pose.translation() += Eigen::Vector3d(0.0, 0.1, 0.0);   // the knife moved
  long long work_short = 0, work_long = 0;
  for (const auto& [frames, work] : {std::pair{300, &work_short}, std::pair{3000, &work_long}}) {
    for (TopologyStrategy strategy : {TopologyStrategy::kStar, TopologyStrategy::kComplete}) {
      const SceneRecognizer recognizer = Learned(strategy, Recording(arrangements, frames));
      std::mt19937 rng(5);
      for (const auto& arrangement : arrangements) {
        const auto instances = recognizer.Recognize(arrangement, {}, *work);
        ASSERT_FALSE(instances.empty());
        EXPECT_DOUBLE_EQ(instances.front().confidence, 1.0) << frames << " frames";
        const auto noisy = sightline::testing::WithDetectorNoise(arrangement, 0.01, 2.0, rng);
        EXPECT_GT(Best(recognizer, noisy), 0.95) << frames << " frames";
      }
    }
  }
  // Ten times the frames of the same arrangements: their copies merge
  // (unmerged, the work would be ten times as much).
  EXPECT_LT(static_cast<double>(work_long), 2.0 * static_cast<double>(work_short))
      << work_short << " steps from 300 frames, " << work_long << " from 3000";
}

}  // namespace
}  // namespace sightline::core
