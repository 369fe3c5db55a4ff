// Recognition on the demonstrations recorded on the real robot
// (../shared/data): the acceptance tests of the foundation issue.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <numbers>
#include <numeric>
#include <random>
#include <set>

#include "core/learner.h"
#include "core/scene_recognizer.h"
#include "tests/support/perturbation.h"
#include "tests/support/real_data.h"
#include "tests/support/scene_data.h"

namespace sightline::core {
namespace {

using testing::LoadCategories;
using testing::LoadObjectDatabase;

struct Learned {
  std::vector<Snapshot> snapshots;
  std::unique_ptr<SceneRecognizer> complete;
  std::unique_ptr<SceneRecognizer> star;
};

// Learning takes a moment per category, so each model is learned once.
class RealData : public ::testing::Test {
 protected:
  static std::map<std::string, Learned>& Models() {
    static std::map<std::string, Learned> models;
    return models;
  }

  // The learned models of `category` from demonstration file `file`.
  static const Learned& Get(const std::filesystem::path& dir, const std::string& file,
                            const std::string& category) {
    auto& models = Models();
    if (auto it = models.find(category); it != models.end()) return it->second;
    const auto categories = LoadCategories(dir / "demonstrations" / file);
    Learned learned;
    learned.snapshots = categories.at(category).snapshots;
    LearnOptions options;
    options.symmetries = LoadObjectDatabase(dir / "env" / "object_database.json");
    options.strategy = TopologyStrategy::kComplete;
    LearnResult complete = Learn(category, learned.snapshots, options);
    EXPECT_TRUE(complete.ok()) << (complete.ok() ? "" : complete.error().message);
    options.strategy = TopologyStrategy::kStar;
    LearnResult star = Learn(category, learned.snapshots, options);
    EXPECT_TRUE(star.ok());
    learned.complete = std::make_unique<SceneRecognizer>(std::move(complete.model()));
    learned.star = std::make_unique<SceneRecognizer>(std::move(star.model()));
    return models.emplace(category, std::move(learned)).first->second;
  }

  static double BestConfidence(const SceneRecognizer& recognizer,
                               const std::vector<ObjectObservation>& objects) {
    const auto instances = recognizer.Recognize(objects);
    return instances.empty() ? 0.0 : instances.front().confidence;
  }
};

// Leaf slots the given model objects fill in the tree.
int SlotsFilledBy(const SceneModel& model, const std::set<int>& objects) {
  int slots = 0;
  for (const Ism& ism : model.isms) {
    for (const IsmMember& member : ism.members) {
      slots += !member.is_sub_scene() && objects.count(member.object) > 0;
    }
  }
  return slots;
}

Eigen::Isometry3d RandomRigidMotion(std::mt19937& rng, bool yaw_only) {
  std::uniform_real_distribution<double> offset(-3.0, 3.0);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  motion.translation() = Eigen::Vector3d(offset(rng), offset(rng), yaw_only ? 0.0 : offset(rng));
  if (yaw_only) {
    motion.linear() = Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    Eigen::Quaterniond q(angle(rng), angle(rng), angle(rng), angle(rng));
    motion.linear() = q.normalized().toRotationMatrix();
  }
  return motion;
}

std::vector<ObjectObservation> Moved(std::vector<ObjectObservation> objects,
                                     const Eigen::Isometry3d& motion) {
  for (auto& o : objects) o.pose = motion * o.pose;
  return objects;
}

// Every n-th snapshot is used where a test walks all of them;
// SIGHTLINE_REAL_DATA_STRIDE raises n for slow builds (the sanitizer pass).
size_t Stride(size_t base) {
  const char* env = std::getenv("SIGHTLINE_REAL_DATA_STRIDE");
  const long factor = env != nullptr ? std::max(1L, std::strtol(env, nullptr, 10)) : 1L;
  return base * static_cast<size_t>(factor);
}

const std::vector<std::pair<std::string, std::string>> kAcceptanceCategories = {
    {"story_1.json", "Gedeck_Ende"},
    {"story_1.json", "gedeck"},
    {"story_1.json", "Gedeck_Schrank_2"},
    {"story_1.json", "Spuelkorb_3"},
    {"scene_complex_ab.json", "Scene_Complex_A"},
    {"scene_complex_ab.json", "Scene_Complex_B"}};

TEST_F(RealData, EveryTrainingSnapshotIsRecognizedWithTheRightObjects) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  for (const auto& [file, category] : kAcceptanceCategories) {
    const Learned& learned = Get(dir, file, category);
    const SceneModel& model = learned.complete->model();
    for (size_t t = 0; t < learned.snapshots.size(); t += Stride(1)) {
      const auto& objects = learned.snapshots[t].objects;
      const auto instances = learned.complete->Recognize(objects);
      ASSERT_FALSE(instances.empty()) << category << " snapshot " << t;
      const SceneInstance& best = instances.front();
      EXPECT_EQ(best.category, category);
      EXPECT_GE(best.confidence, 0.99) << category << " snapshot " << t;
      EXPECT_EQ(best.matched.size(), objects.size()) << category << " snapshot " << t;
      for (const MatchedObject& match : best.matched) {
        const SceneObject& slot = model.objects[match.model_object];
        EXPECT_EQ(objects[match.input_index].type, slot.type);
        EXPECT_EQ(objects[match.input_index].id, slot.id);
      }
    }
  }
}

TEST_F(RealData, RemovingObjectsLowersConfidenceByTheirShareOfTheObjects) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(7);
  for (const auto& [file, category] : kAcceptanceCategories) {
    const Learned& learned = Get(dir, file, category);
    for (const SceneRecognizer* recognizer : {learned.star.get(), learned.complete.get()}) {
      const SceneModel& model = recognizer->model();
      for (size_t t = 0; t < learned.snapshots.size(); t += Stride(17)) {
        const auto& full = learned.snapshots[t].objects;
        const int n = static_cast<int>(full.size());
        for (int k = 1; k < n; k += 2) {
          std::vector<int> order(n);
          std::iota(order.begin(), order.end(), 0);
          std::shuffle(order.begin(), order.end(), rng);
          std::vector<ObjectObservation> kept;
          std::set<int> removed;  // model objects
          for (int i = 0; i < n; ++i) {
            const auto& o = full[order[i]];
            const int slot =
                static_cast<int>(std::find_if(model.objects.begin(), model.objects.end(),
                                              [&](const SceneObject& s) {
                                                return s.type == o.type && s.id == o.id;
                                              }) -
                                 model.objects.begin());
            if (i < k) {
              removed.insert(slot);
            } else {
              kept.push_back(o);
            }
          }
          const auto instances = recognizer->Recognize(kept);
          ASSERT_FALSE(instances.empty())
              << category << " snapshot " << t << " k=" << k << " isms " << model.isms.size();
          const double expected =
              1.0 - static_cast<double>(removed.size()) / static_cast<double>(model.objects.size());
          const std::set<int> missing(instances.front().missing.begin(),
                                      instances.front().missing.end());
          // A star explains every remaining slot. In a deeper tree the same
          // holds with fewer than a third of the objects gone; with more gone,
          // sub-scenes are left with one or two objects whose predicted
          // frames may no longer agree within the tolerances, so a slot can
          // be lost, but never gained.
          const bool exact = model.isms.size() == 1 || 3 * k < n;
          if (exact) {
            EXPECT_NEAR(instances.front().confidence, expected, 1e-9)
                << category << " snapshot " << t << " k=" << k << " isms " << model.isms.size();
            EXPECT_EQ(missing, removed);
          } else {
            EXPECT_LE(instances.front().confidence, expected + 1e-9);
            EXPECT_TRUE(
                std::includes(missing.begin(), missing.end(), removed.begin(), removed.end()));
          }
          if (exact) {
            EXPECT_NEAR(instances.front().coverage, static_cast<double>(n - k) / n, 1e-12);
          }
        }
      }
    }
  }
}

TEST_F(RealData, TranslationAndTurnAboutTheVerticalKeepConfidenceWithSymmetricObjects) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(11);
  for (const auto& [file, category] : kAcceptanceCategories) {
    const Learned& learned = Get(dir, file, category);
    for (size_t t = 0; t < learned.snapshots.size(); t += Stride(23)) {
      // Partial configurations too: confidence below 1 must be kept as well.
      std::vector<ObjectObservation> objects = learned.snapshots[t].objects;
      objects.erase(objects.begin() + static_cast<long>(t % objects.size()));
      for (const SceneRecognizer* recognizer : {learned.star.get(), learned.complete.get()}) {
        const double before = BestConfidence(*recognizer, objects);
        for (int trial = 0; trial < 3; ++trial) {
          const auto motion = RandomRigidMotion(rng, /*yaw_only=*/true);
          EXPECT_NEAR(BestConfidence(*recognizer, Moved(objects, motion)), before, 1e-9)
              << category << " snapshot " << t;
        }
      }
    }
  }
}

TEST_F(RealData, AnyRigidMotionKeepsConfidenceWithoutSymmetricObjects) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(13);
  const Learned& learned = Get(dir, "office_markers.json", "office2016");
  for (const auto& object : learned.complete->model().objects) {
    ASSERT_EQ(object.symmetry.symmetry, Symmetry::kNone) << object.type;
  }
  for (size_t t = 0; t < learned.snapshots.size(); t += Stride(5)) {
    std::vector<ObjectObservation> objects = learned.snapshots[t].objects;
    for (const SceneRecognizer* recognizer : {learned.star.get(), learned.complete.get()}) {
      const double full = BestConfidence(*recognizer, objects);
      EXPECT_GE(full, 0.99);
      std::vector<ObjectObservation> partial(objects.begin() + 1, objects.end());
      const double part = BestConfidence(*recognizer, partial);
      for (int trial = 0; trial < 3; ++trial) {
        const auto motion = RandomRigidMotion(rng, /*yaw_only=*/false);
        EXPECT_NEAR(BestConfidence(*recognizer, Moved(objects, motion)), full, 1e-9);
        EXPECT_NEAR(BestConfidence(*recognizer, Moved(partial, motion)), part, 1e-9);
      }
    }
  }
}

TEST_F(RealData, ClutterNeitherLowersTheTrueInstanceNorAddsAConfidentSecondOne) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> coordinate(-4.0, 4.0);
  const std::vector<std::string> unrelated = {"Amicelli", "Margarine", "NutellaGo", "Sweetener",
                                              "Burti",    "Rusk",      "Zwieback",  "Granini"};
  for (const auto& [file, category] : kAcceptanceCategories) {
    const Learned& learned = Get(dir, file, category);
    for (size_t t = 0; t < learned.snapshots.size(); t += Stride(29)) {
      std::vector<ObjectObservation> objects = learned.snapshots[t].objects;
      const double clean = BestConfidence(*learned.complete, objects);
      // 20 objects of unrelated types anywhere, and a second copy of every
      // scene object type (id unknown, so it may fill any slot) 3-5 m away,
      // each at its own random spot.
      for (int i = 0; i < 20; ++i) {
        ObjectObservation o;
        o.type = unrelated[i % unrelated.size()];
        o.id = std::to_string(i);
        o.pose = RandomRigidMotion(rng, false);
        objects.push_back(o);
      }
      const size_t n = learned.snapshots[t].objects.size();
      for (size_t i = 0; i < n; ++i) {
        ObjectObservation extra = objects[i];
        extra.id = "";
        extra.pose = RandomRigidMotion(rng, true) * extra.pose;
        extra.pose.translation() += Eigen::Vector3d(3.0 + static_cast<double>(i) * 0.25, 4.0, 0.0);
        objects.push_back(extra);
      }
      RecognitionOptions all;
      all.max_instances = -1;
      for (const SceneRecognizer* recognizer : {learned.star.get(), learned.complete.get()}) {
        const auto instances = recognizer->Recognize(objects, all);
        ASSERT_FALSE(instances.empty());
        EXPECT_NEAR(instances.front().confidence,
                    BestConfidence(*recognizer, learned.snapshots[t].objects), 1e-9);
        for (const MatchedObject& m : instances.front().matched)
          EXPECT_LT(m.input_index, static_cast<int>(n));
        for (size_t i = 1; i < instances.size(); ++i) {
          EXPECT_LE(instances[i].confidence, 0.5) << category << " snapshot " << t;
        }
      }
      EXPECT_GE(clean, 0.99);
    }
  }
}

// "Away from its place": 30 and 60 cm horizontally outward from the
// scene's centre, in a star from its centre object (round a symmetric centre
// only the distance and height are relations, so a move along the circle
// keeps them). In a star every member has one relation, so it loses its
// slot's credit: at least half at 30 cm (beyond the inner edge of the
// tolerance), all of it at 60 cm. In the complete topology an object also
// keeps relations to objects that the demonstrator moved a lot (breakfast
// items, cutlery), and the moved spot can lie within one of those
// demonstrated variations; there it must still lose as much of one slot.
TEST_F(RealData, MovingOneObjectAwayCostsItsShare) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  for (const auto& [file, category] : kAcceptanceCategories) {
    const Learned& learned = Get(dir, file, category);
    for (const SceneRecognizer* recognizer : {learned.star.get(), learned.complete.get()}) {
      const SceneModel& model = recognizer->model();
      const bool star = model.isms.size() == 1;
      // A star loses the moved object's one slot; the complete topology at
      // least one slot of some object, which costs the least for the object
      // with the most slots.
      int most_slots = 1;
      for (int o = 0; o < static_cast<int>(model.objects.size()); ++o)
        most_slots = std::max(most_slots, SlotsFilledBy(model, {o}));
      for (size_t t = 0; t < learned.snapshots.size(); t += Stride(31)) {
        const auto& objects = learned.snapshots[t].objects;
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (const auto& o : objects) centre += o.pose.translation();
        centre /= static_cast<double>(objects.size());
        const double before = BestConfidence(*recognizer, objects);
        const SceneObject& reference = model.objects[model.isms[0].reference_object];
        for (size_t i = 0; i < objects.size(); ++i) {
          std::vector<ObjectObservation> moved = objects;
          Eigen::Vector3d from = centre;
          for (const auto& o : objects) {
            if (star && o.type == reference.type && o.id == reference.id && &o != &objects[i])
              from = o.pose.translation();
          }
          Eigen::Vector3d outward = moved[i].pose.translation() - from;
          outward.z() = 0.0;
          const double share =
              1.0 / (static_cast<double>(model.objects.size()) * (star ? 1.0 : most_slots));
          // 30 cm is beyond the inner edge of every member's tolerance here
          // (at most half its credit left), 60 cm beyond the outer edge.
          for (const auto& [distance, cost] : {std::pair{0.3, 0.5}, std::pair{0.6, 1.0}}) {
            moved[i].pose.translation() =
                objects[i].pose.translation() + distance * outward.normalized();
            EXPECT_LE(BestConfidence(*recognizer, moved), before - cost * share + 1e-9)
                << category << (star ? " star" : " complete") << " snapshot " << t << " moved "
                << objects[i].type << " " << distance << " m";
          }
        }
      }
    }
  }
}

// The false positive that motivates ISM trees: every object placed as it was
// once demonstrated relative to the star's centre, but taken from different
// demonstrations, so the objects disagree with each other.
TEST_F(RealData, StarAcceptsAMixedConfigurationThatTheCompleteTopologyRejects) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(19);
  int found = 0;
  for (const auto& [file, category] : kAcceptanceCategories) {
    const Learned& learned = Get(dir, file, category);
    const SceneModel& star = learned.star->model();
    const Ism& root = star.isms[0];
    const int center = root.reference_object;
    for (int trial = 0; trial < 40; ++trial) {
      std::uniform_int_distribution<size_t> pick(0, learned.snapshots.size() - 1);
      const auto& base = learned.snapshots[pick(rng)].objects;
      auto center_it = std::find_if(base.begin(), base.end(), [&](const ObjectObservation& o) {
        return o.type == star.objects[center].type && o.id == star.objects[center].id;
      });
      if (center_it == base.end()) continue;
      std::vector<ObjectObservation> mixed = {*center_it};
      for (const IsmMember& member : root.members) {
        if (member.object == center || member.relations.empty()) continue;
        std::uniform_int_distribution<size_t> k(0, member.relations.size() - 1);
        ObjectObservation o;
        o.type = star.objects[member.object].type;
        o.id = star.objects[member.object].id;
        // Relations are stored in the centre's frame, which is the centre's
        // pose unless it is symmetric (then the recognized frame is used).
        const auto instances = learned.star->Recognize({*center_it});
        if (instances.empty()) break;
        o.pose = instances.front().reference_pose * member.relations[k(rng)];
        mixed.push_back(o);
      }
      const double by_star = BestConfidence(*learned.star, mixed);
      const double by_complete = BestConfidence(*learned.complete, mixed);
      if (by_star >= 0.99 && by_complete < 0.99) {
        ++found;
        break;
      }
    }
  }
  EXPECT_GE(found, 1) << "no star false positive that the complete topology rejects";
}

}  // namespace
}  // namespace sightline::core

namespace sightline::core {
namespace {

// Every shared category, learned three ways (star, complete, and the default
// learning), each once.
class EveryCategory : public ::testing::Test {
 protected:
  struct Models {
    std::string name;
    std::vector<Snapshot> complete_snapshots;  // those holding every object
    std::vector<std::string> unrelated_types;  // object types the category lacks
    std::vector<std::pair<std::string, std::unique_ptr<SceneRecognizer>>> recognizers;
  };

  // Under the sanitizers (SIGHTLINE_REAL_DATA_STRIDE > 1) the default
  // learning, which takes the longest, is left to the optimized pass.
  static const std::vector<Models>& All(const std::filesystem::path& dir) {
    static std::vector<Models> all = [&] {
      std::vector<Models> out;
      const SymmetryTable database = LoadObjectDatabase(dir / "env" / "object_database.json");
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(dir / "demonstrations"))
        if (e.path().extension() == ".json") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      std::vector<std::pair<std::string, TopologyStrategy>> strategies = {
          {"star", TopologyStrategy::kStar}, {"complete", TopologyStrategy::kComplete}};
      if (Stride(1) == 1) strategies.push_back({"default", TopologyStrategy::kOptimized});
      for (const auto& file : files) {
        for (auto& [name, data] : LoadCategories(file)) {
          Models models;
          models.name = name;
          std::set<std::pair<std::string, std::string>> objects;
          std::set<std::string> types;
          for (const auto& s : data.snapshots)
            for (const auto& o : s.objects) {
              objects.insert({o.type, o.id});
              types.insert(o.type);
            }
          for (const auto& s : data.snapshots)
            if (s.objects.size() == objects.size()) models.complete_snapshots.push_back(s);
          for (const auto& [type, symmetry] : database)
            if (types.count(type) == 0) models.unrelated_types.push_back(type);
          LearnOptions options;
          options.symmetries = database;
          for (const auto& [type, symmetry] : data.symmetries) options.symmetries[type] = symmetry;
          for (const auto& [label, strategy] : strategies) {
            options.strategy = strategy;
            LearnResult learned = Learn(name, data.snapshots, options);
            EXPECT_TRUE(learned.ok()) << name << " " << label;
            if (!learned.ok()) continue;
            models.recognizers.emplace_back(
                label, std::make_unique<SceneRecognizer>(std::move(learned.model())));
          }
          out.push_back(std::move(models));
        }
      }
      return out;
    }();
    return all;
  }

  static double Best(const SceneRecognizer& recognizer,
                     const std::vector<ObjectObservation>& objects,
                     const RecognitionOptions& options = {}) {
    const auto instances = recognizer.Recognize(objects, options);
    return instances.empty() ? 0.0 : instances.front().confidence;
  }
};

// Invariance as a property: any own snapshot, turned about the vertical by a
// random angle, moved anywhere and among unrelated clutter, is the scene in
// full, in every topology.
TEST_F(EveryCategory, OwnSnapshotsAnywhereAmongClutterScoreOne) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> shift(-50.0, 50.0);
  for (const auto& models : All(dir)) {
    const auto& own = models.complete_snapshots;
    ASSERT_FALSE(own.empty()) << models.name;
    for (size_t t = 0; t < own.size(); t += Stride(std::max<size_t>(1, own.size() / 12))) {
      const auto query = testing::WithClutter(
          testing::RigidlyMoved(own[t].objects, yaw(rng),
                                Eigen::Vector3d(shift(rng), shift(rng), shift(rng) / 50.0)),
          models.unrelated_types, 10, rng);
      for (const auto& [label, recognizer] : models.recognizers) {
        EXPECT_DOUBLE_EQ(Best(*recognizer, query), 1.0)
            << models.name << " " << label << " snapshot " << t;
      }
    }
  }
}

// A detector that reports types without ids leaves the recognizer to find
// which object is which: an own snapshot, clean or noisy, scores as it does
// with ids, and among many id-less copies of it on a floor the best
// instance is one whole copy, its objects all from the same place.
TEST_F(EveryCategory, WithoutIdsTheBestAnswerIsTheOneWithIdsEvenAmongManyCopies) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(30);
  auto without_ids = [](std::vector<ObjectObservation> objects) {
    for (ObjectObservation& o : objects) o.id.clear();
    return objects;
  };
  for (const auto& models : All(dir)) {
    const auto& own = models.complete_snapshots;
    const auto& middle = own[own.size() / 2].objects;
    const auto noisy = testing::WithDetectorNoise(middle, 0.01, 2.0, rng);
    // Copies stand apart by the scene's extent and three metres more.
    double extent = 0.0;
    for (const auto& a : middle)
      for (const auto& b : middle)
        extent = std::max(extent, (a.pose.translation() - b.pose.translation()).norm());
    constexpr int kCopies = 40;  // more than the recognizer compares one by one
    const auto crowd = testing::Crowd(middle, kCopies, extent + 3.0, rng);
    for (const auto& [label, recognizer] : models.recognizers) {
      EXPECT_DOUBLE_EQ(Best(*recognizer, without_ids(middle)), Best(*recognizer, middle))
          << models.name << " " << label;
      EXPECT_NEAR(Best(*recognizer, without_ids(noisy)), Best(*recognizer, noisy), 1e-9)
          << models.name << " " << label << ", noisy";
      const auto instances = recognizer->Recognize(crowd);
      ASSERT_FALSE(instances.empty()) << models.name << " " << label;
      EXPECT_DOUBLE_EQ(instances.front().confidence, 1.0) << models.name << " " << label;
      EXPECT_EQ(instances.front().matched.size(), middle.size()) << models.name << " " << label;
      for (const MatchedObject& a : instances.front().matched) {
        for (const MatchedObject& b : instances.front().matched) {
          EXPECT_LE(
              (crowd[a.input_index].pose.translation() - crowd[b.input_index].pose.translation())
                  .norm(),
              extent + 1e-6)
              << models.name << " " << label << ": objects of two copies in one instance";
        }
      }
    }
  }
}

// The bound a server uses to pass over models before recognizing never
// passes over one that would answer: on random subsets of own snapshots
// (ids kept or not, noisy, among clutter) no instance scores above it.
TEST_F(EveryCategory, NoInstanceScoresAboveTheConfidenceBound) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(32);
  std::bernoulli_distribution keep(0.5);
  int queried = 0, instances_seen = 0, tight = 0;
  for (const auto& models : All(dir)) {
    const auto& own = models.complete_snapshots;
    for (size_t t = 0; t < own.size(); t += Stride(std::max<size_t>(1, own.size() / 6))) {
      std::vector<ObjectObservation> subset;
      for (ObjectObservation o : testing::WithDetectorNoise(own[t].objects, 0.01, 2.0, rng)) {
        if (!keep(rng)) continue;
        if (keep(rng)) o.id.clear();
        subset.push_back(std::move(o));
      }
      const auto query = testing::WithClutter(subset, models.unrelated_types, 5, rng);
      for (const auto& [label, recognizer] : models.recognizers) {
        const double bound = recognizer->ConfidenceBound(PresentObjects(query));
        EXPECT_EQ(bound == 0.0, subset.empty()) << models.name << " " << label;
        queried += !subset.empty();
        RecognitionOptions all;
        all.max_instances = -1;
        for (const SceneInstance& instance : recognizer->Recognize(query, all)) {
          ++instances_seen;
          tight += instance.confidence == bound;
          EXPECT_LE(instance.confidence, bound) << models.name << " " << label << " snapshot " << t;
        }
      }
    }
  }
  // Most queries with an object of the scene find an instance of it.
  EXPECT_GT(instances_seen, queried / 2);
  // Correctly placed subsets score their share of the objects: the bound.
  EXPECT_GT(tight, instances_seen / 4);
}

// A typical detector (the noise declared by default, 2 cm and 4 degrees, and
// below it) costs an own snapshot little, and one object moved 30-60 cm off
// its place is rarely taken into the scene. Star models: the fastest to
// learn, and the ones whose every member hangs on one relation.
TEST_F(EveryCategory, DetectorNoiseCostsLittleWhileADisplacedObjectStaysOut) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> distance(0.30, 0.60);
  double noisy = 0.0, clean = 0.0;
  int queries = 0, displaced = 0, matched = 0;
  for (const auto& models : All(dir)) {
    const SceneRecognizer& star = *models.recognizers.front().second;
    const auto& own = models.complete_snapshots;
    for (size_t t = 0; t < own.size(); t += Stride(std::max<size_t>(1, own.size() / 12))) {
      noisy += Best(star, testing::WithDetectorNoise(own[t].objects, 0.01, 2.0, rng));
      clean += Best(star, own[t].objects);
      ++queries;
      auto query = own[t].objects;
      const size_t victim = t % query.size();
      query[victim].pose = testing::Displaced(query[victim].pose, distance(rng), rng);
      const auto instances = star.Recognize(query);
      ++displaced;
      if (!instances.empty()) {
        for (const MatchedObject& m : instances.front().matched)
          matched += m.input_index == static_cast<int>(victim);
      }
    }
  }
  ASSERT_GT(queries, 0);
  EXPECT_DOUBLE_EQ(clean / queries, 1.0);
  EXPECT_GE(noisy / queries, 0.98);
  EXPECT_LE(static_cast<double>(matched) / displaced, 0.05) << matched << " of " << displaced;
}

// Declaring a larger noise widens the tolerance: a snapshot under 3 cm and
// 6 degrees of noise scores more when the query says so than under the
// default declaration.
TEST_F(EveryCategory, ADeclaredNoiseIsTolerated) {
  SIGHTLINE_REQUIRE_REAL_DATA(dir);
  std::mt19937 rng(37);
  RecognitionOptions declared;
  double with = 0.0, without = 0.0;
  int queries = 0;
  for (const auto& models : All(dir)) {
    const SceneRecognizer& star = *models.recognizers.front().second;
    declared.parameters = star.model().parameters;
    declared.parameters->detector_noise = {0.03, 6.0};
    const auto& own = models.complete_snapshots;
    for (size_t t = 0; t < own.size(); t += Stride(std::max<size_t>(1, own.size() / 12))) {
      const auto query = testing::WithDetectorNoise(own[t].objects, 0.03, 6.0, rng);
      with += Best(star, query, declared);
      without += Best(star, query);
      ++queries;
    }
  }
  ASSERT_GT(queries, 0);
  EXPECT_GT(with / queries, without / queries + 0.02);
  EXPECT_GE(with / queries, 0.95);
}

}  // namespace
}  // namespace sightline::core
