// The search-session policy (search.md §5): judging the sought categories
// and choosing what the next view is planned on.
#include "core/search/search_step.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/learner.h"
#include "core/pose_prediction/pose_predictor.h"
#include "core/scene_recognizer.h"
#include "tests/core/synthetic_scene.h"

namespace sightline::core {
namespace {

using testing::Jittered;
using testing::Object;

constexpr char kNotRecognized[] =
    "no predictions: no sought scene has been recognized yet; search without guidance (e.g. a "
    "coverage pattern) until an object of one is found";
constexpr char kNothingMissing[] =
    "no predictions: the recognized scenes have no missing object left";

// --- Judging ---------------------------------------------------------------

CategoryInstance Judged(const std::string& category, double confidence, std::vector<int> missing) {
  CategoryInstance c;
  c.category = category;
  c.instance.confidence = confidence;
  c.instance.missing = std::move(missing);
  return c;
}

TEST(JudgeCategories, TheFirstInstanceOfACategoryIsItsBest) {
  const std::vector<CategoryInstance> instances = {
      Judged("setting", 0.5, {2}), Judged("shelf", 1.0, {}), Judged("setting", 1.0, {})};
  const Judgement j = JudgeCategories({"shelf", "setting", "absent"}, instances, {});
  EXPECT_EQ(j.best, (std::vector<int>{1, 0, -1}));
  // The complete instance of setting is not its best: setting is incomplete.
  EXPECT_EQ(j.complete, (std::set<std::string>{"shelf"}));
  EXPECT_FALSE(j.done);
}

TEST(JudgeCategories, AllNeedsEveryCategoryAnyNeedsOne) {
  const std::vector<CategoryInstance> one_complete = {Judged("setting", 1.0, {}),
                                                      Judged("shelf", 0.5, {1})};
  JudgeOptions all;
  JudgeOptions any;
  any.completion = Completion::kAnyCategory;
  EXPECT_FALSE(JudgeCategories({"setting", "shelf"}, one_complete, all).done);
  EXPECT_TRUE(JudgeCategories({"setting", "shelf"}, one_complete, any).done);

  const std::vector<CategoryInstance> both_complete = {Judged("setting", 1.0, {}),
                                                       Judged("shelf", 0.9, {})};
  EXPECT_TRUE(JudgeCategories({"setting", "shelf"}, both_complete, all).done);
  const std::vector<CategoryInstance> none_complete = {Judged("setting", 0.7, {3}),
                                                       Judged("shelf", 0.5, {1})};
  EXPECT_FALSE(JudgeCategories({"setting", "shelf"}, none_complete, any).done);
}

TEST(JudgeCategories, MinConfidenceToleratesRoundingOnly) {
  JudgeOptions options;
  options.min_confidence = 0.8;
  EXPECT_EQ(JudgeCategories({"setting"}, {Judged("setting", 0.8 - 5e-10, {})}, options).complete,
            (std::set<std::string>{"setting"}));
  EXPECT_TRUE(
      JudgeCategories({"setting"}, {Judged("setting", 0.8 - 2e-9, {})}, options).complete.empty());
  // Every object must be there, whatever the confidence.
  EXPECT_TRUE(
      JudgeCategories({"setting"}, {Judged("setting", 1.0, {0})}, options).complete.empty());
  EXPECT_EQ(JudgeOptions{}.min_confidence, 0.85);
}

TEST(JudgeCategories, ACategoryWithoutInstanceIsIncomplete) {
  JudgeOptions any;
  any.completion = Completion::kAnyCategory;
  const Judgement all = JudgeCategories({"setting", "shelf"}, {Judged("setting", 1.0, {})}, {});
  EXPECT_EQ(all.best, (std::vector<int>{0, -1}));
  EXPECT_EQ(all.complete, (std::set<std::string>{"setting"}));
  EXPECT_FALSE(all.done);
  const Judgement nothing = JudgeCategories({"shelf"}, {Judged("setting", 1.0, {})}, any);
  EXPECT_EQ(nothing.best, (std::vector<int>{-1}));
  EXPECT_FALSE(nothing.done);
}

// --- The step ----------------------------------------------------------------

const std::vector<ObjectObservation> kSetting = {
    Object("Plate", {0, 0, 0}), Object("Knife", {0.2, 0, 0}, 0.3), Object("Fork", {-0.2, 0, 0}),
    Object("Cup", {0.25, 0.2, 0}, 1.0)};
const std::vector<ObjectObservation> kShelf = {Object("Book", {3, 0, 0}),
                                               Object("Vase", {3.3, 0.1, 0})};

SceneRecognizer Learned(const std::string& category, const std::vector<ObjectObservation>& layout) {
  LearnOptions options;
  options.strategy = TopologyStrategy::kStar;
  LearnResult r = Learn(category, Jittered(layout, 10, 0.002), options);
  EXPECT_TRUE(r.ok());
  return SceneRecognizer(std::move(r.model()));
}

std::vector<ObjectObservation> Objects(const std::vector<std::string>& types) {
  std::vector<ObjectObservation> out;
  for (const auto* layout : {&kSetting, &kShelf})
    for (const ObjectObservation& o : *layout)
      if (std::find(types.begin(), types.end(), o.type) != types.end()) out.push_back(o);
  return out;
}

// The planner's stand-in: finds a view or not as scripted per call, and
// remembers what it was asked to plan on.
struct Planner {
  std::vector<bool> finds;
  std::vector<std::vector<PredictedPose>> calls;

  ViewPlanner Fn() {
    return [this](const std::vector<PredictedPose>& poses) {
      const int call = static_cast<int>(calls.size());
      calls.push_back(poses);
      PlannedView view;
      view.nbv.found = finds.at(call);
      view.nbv.reason = view.nbv.found ? "" : "no view is worth it: call " + std::to_string(call);
      view.nbv.iterations = call + 1;
      view.active_poses = static_cast<int>(poses.size());
      return view;
    };
  }
};

// Demonstrated objects per category, as the store would give them.
struct Demonstrations {
  std::map<std::string, std::shared_ptr<const std::vector<DemonstratedObject>>> of;
  std::vector<std::string> asked;

  DemonstratedSource Fn() {
    return [this](const std::string& category) {
      asked.push_back(category);
      const auto it = of.find(category);
      return it == of.end() ? nullptr : it->second;
    };
  }
};

class SearchStepTest : public ::testing::Test {
 protected:
  SearchStepTest() {
    demonstrations.of["setting"] = std::make_shared<const std::vector<DemonstratedObject>>(
        DemonstratedObjects(Jittered(kSetting, 10, 0.002)));
    demonstrations.of["shelf"] = std::make_shared<const std::vector<DemonstratedObject>>(
        DemonstratedObjects(Jittered(kShelf, 10, 0.002)));
  }

  // The instances recognition finds among `found`, best first.
  std::vector<CategoryInstance> Recognized(const std::vector<ObjectObservation>& found) const {
    std::vector<CategoryInstance> out;
    for (const auto* r : {&setting, &shelf})
      for (SceneInstance& instance : r->Recognize(found))
        out.push_back({r->model().category, &r->model(), std::move(instance)});
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
      return a.instance.confidence > b.instance.confidence;
    });
    return out;
  }

  SearchStepResult Step(const std::vector<std::string>& categories,
                        const std::vector<ObjectObservation>& found,
                        const SearchStepOptions& options) {
    return SearchStep(categories, Recognized(found), found, options, planner.Fn(),
                      demonstrations.Fn());
  }

  const SceneRecognizer setting = Learned("setting", kSetting);
  const SceneRecognizer shelf = Learned("shelf", kShelf);
  Planner planner;
  Demonstrations demonstrations;
};

SearchStepOptions WithPlaces(bool search_demonstrated_places = true) {
  SearchStepOptions options;
  options.pose_budget = 40;
  options.search_demonstrated_places = search_demonstrated_places;
  return options;
}

TEST_F(SearchStepTest, PlansOnThePredictionsWhenAViewIsFoundThere) {
  planner.finds = {true};
  const SearchStepResult r = Step({"setting"}, Objects({"Plate", "Knife", "Fork"}), WithPlaces());
  ASSERT_EQ(r.predictions.size(), 40u);
  for (const PredictedPose& p : r.predictions) {
    EXPECT_EQ(p.type, "Cup");
    EXPECT_EQ(p.instance, 0);
  }
  EXPECT_EQ(r.prediction_categories, std::vector<std::string>(40, "setting"));
  ASSERT_EQ(planner.calls.size(), 1u);
  EXPECT_EQ(planner.calls[0].size(), r.predictions.size());
  EXPECT_TRUE(r.view.nbv.found);
  EXPECT_EQ(r.view.active_poses, 40);
  EXPECT_FALSE(r.demonstrated);
  EXPECT_TRUE(r.unavailable_category.empty());
  // The demonstrations are not read when the predictions give a view.
  EXPECT_TRUE(demonstrations.asked.empty());
}

TEST_F(SearchStepTest, FallsBackToThePlacesWhenThePredictionsGiveNoView) {
  planner.finds = {false, true};
  const SearchStepResult r = Step({"setting"}, Objects({"Plate", "Knife", "Fork"}), WithPlaces());
  ASSERT_EQ(planner.calls.size(), 2u);
  EXPECT_EQ(planner.calls[0][0].instance, 0);  // the predictions first
  EXPECT_EQ(demonstrations.asked, std::vector<std::string>{"setting"});
  ASSERT_FALSE(r.predictions.empty());
  EXPECT_EQ(r.predictions.size(), planner.calls[1].size());
  for (const PredictedPose& p : r.predictions) {
    EXPECT_EQ(p.type, "Cup");  // the only object not found
    EXPECT_EQ(p.instance, -1);
  }
  EXPECT_EQ(r.prediction_categories, std::vector<std::string>(r.predictions.size(), "setting"));
  EXPECT_TRUE(r.view.nbv.found);
  EXPECT_EQ(r.view.nbv.iterations, 2);  // the second plan's
  EXPECT_TRUE(r.demonstrated);
}

TEST_F(SearchStepTest, KeepsThePredictionsWhenThePlacesGiveNoViewEither) {
  planner.finds = {false, false};
  const SearchStepResult r = Step({"setting"}, Objects({"Plate", "Knife", "Fork"}), WithPlaces());
  ASSERT_EQ(planner.calls.size(), 2u);
  ASSERT_EQ(r.predictions.size(), 40u);
  EXPECT_EQ(r.predictions[0].instance, 0);
  EXPECT_FALSE(r.view.nbv.found);
  EXPECT_EQ(r.view.nbv.reason, "no view is worth it: call 0");
  EXPECT_EQ(r.view.active_poses, 40);
  EXPECT_FALSE(r.demonstrated);
}

TEST_F(SearchStepTest, WithoutPredictionsPlansOnThePlacesAndKeepsThemEvenWithoutView) {
  for (const bool finds : {true, false}) {
    SCOPED_TRACE(finds);
    planner = {};
    planner.finds = {finds};
    const SearchStepResult r = Step({"shelf"}, {}, WithPlaces());
    ASSERT_EQ(planner.calls.size(), 1u);
    ASSERT_FALSE(r.predictions.empty());
    EXPECT_EQ(r.predictions.size(), planner.calls[0].size());
    EXPECT_EQ(r.predictions[0].instance, -1);
    EXPECT_EQ(r.prediction_categories, std::vector<std::string>(r.predictions.size(), "shelf"));
    EXPECT_EQ(r.view.nbv.found, finds);
    EXPECT_EQ(r.view.nbv.reason, finds ? "" : "no view is worth it: call 0");
    EXPECT_EQ(r.demonstrated, finds);
  }
}

TEST_F(SearchStepTest, PlacesOnlyOfIncompleteCategoriesAndOnlyWhenEnabled) {
  // The setting is complete, the shelf not even begun.
  const std::vector<ObjectObservation> found = Objects({"Plate", "Knife", "Fork", "Cup"});
  planner.finds = {true};
  const SearchStepResult r = Step({"setting", "shelf"}, found, WithPlaces());
  EXPECT_EQ(r.judgement.complete, (std::set<std::string>{"setting"}));
  EXPECT_EQ(demonstrations.asked, std::vector<std::string>{"shelf"});
  ASSERT_FALSE(r.predictions.empty());
  for (std::size_t i = 0; i < r.predictions.size(); ++i) {
    EXPECT_TRUE(r.predictions[i].type == "Book" || r.predictions[i].type == "Vase");
    EXPECT_EQ(r.prediction_categories[i], "shelf");
  }

  planner = {};
  demonstrations.asked.clear();
  const SearchStepResult off = Step({"setting", "shelf"}, found, WithPlaces(false));
  EXPECT_TRUE(demonstrations.asked.empty());
  EXPECT_TRUE(planner.calls.empty());
  EXPECT_TRUE(off.predictions.empty());
  EXPECT_FALSE(off.view.nbv.found);
  EXPECT_FALSE(off.demonstrated);
}

TEST_F(SearchStepTest, PlacesShareTheBudgetOverTheIncompleteCategories) {
  SearchStepOptions options = WithPlaces();
  options.pose_budget = 10;
  planner.finds = {true};
  const SearchStepResult both = Step({"setting", "shelf"}, {}, options);
  // Half the budget each, in the order of the sought categories.
  const auto setting_places = DemonstratedPlaces(*demonstrations.of["setting"], {}, 5);
  const auto shelf_places = DemonstratedPlaces(*demonstrations.of["shelf"], {}, 5);
  ASSERT_EQ(both.predictions.size(), setting_places.size() + shelf_places.size());
  for (std::size_t i = 0; i < both.predictions.size(); ++i) {
    const bool of_setting = i < setting_places.size();
    const PredictedPose& expected =
        of_setting ? setting_places[i] : shelf_places[i - setting_places.size()];
    EXPECT_EQ(both.predictions[i].type, expected.type);
    EXPECT_TRUE(both.predictions[i].T_world_object.isApprox(expected.T_world_object));
    EXPECT_EQ(both.prediction_categories[i], of_setting ? "setting" : "shelf");
  }
  // Alone, the shelf gets the whole budget.
  planner = {};
  planner.finds = {true};
  const SearchStepResult alone =
      Step({"setting", "shelf"}, Objects({"Plate", "Knife", "Fork", "Cup"}), options);
  EXPECT_EQ(alone.predictions.size(), 10u);
  EXPECT_GT(alone.predictions.size(), shelf_places.size());
}

TEST_F(SearchStepTest, WhyThereIsNothingToLookAt) {
  // Nothing recognized and no places to fall back on.
  const SearchStepResult none = Step({"setting", "shelf"}, {}, WithPlaces(false));
  EXPECT_FALSE(none.view.nbv.found);
  EXPECT_EQ(none.view.nbv.reason, kNotRecognized);
  EXPECT_TRUE(none.predictions.empty());
  EXPECT_TRUE(planner.calls.empty());
  EXPECT_TRUE(demonstrations.asked.empty());

  // A recognized scene with every object, short of the confidence asked
  // for: incomplete, yet nothing left to predict. No demonstrated object is
  // missing either.
  SearchStepOptions options = WithPlaces();
  options.judge.min_confidence = 1.5;
  const SearchStepResult full = Step({"setting"}, kSetting, options);
  EXPECT_TRUE(full.judgement.complete.empty());
  EXPECT_EQ(demonstrations.asked, std::vector<std::string>{"setting"});
  EXPECT_FALSE(full.view.nbv.found);
  EXPECT_EQ(full.view.nbv.reason, kNothingMissing);
  EXPECT_TRUE(full.predictions.empty());
  EXPECT_TRUE(planner.calls.empty());
}

TEST_F(SearchStepTest, CompleteCategoriesPredictNothing) {
  // The setting's best instance is complete; a partial one of it would
  // predict the cup, were the setting still sought.
  const std::vector<ObjectObservation> found = Objects({"Plate", "Knife", "Fork", "Book"});
  std::vector<CategoryInstance> instances = Recognized(found);
  ASSERT_EQ(instances[0].category, "setting");
  CategoryInstance complete = instances[0];
  complete.instance.missing.clear();
  complete.instance.confidence = 1.0;
  instances.insert(instances.begin(), complete);
  planner.finds = {true};
  const SearchStepResult r = SearchStep({"setting", "shelf"}, instances, found, WithPlaces(false),
                                        planner.Fn(), demonstrations.Fn());
  EXPECT_EQ(r.judgement.complete, (std::set<std::string>{"setting"}));
  ASSERT_FALSE(r.predictions.empty());
  for (std::size_t i = 0; i < r.predictions.size(); ++i) {
    EXPECT_EQ(r.predictions[i].type, "Vase");
    EXPECT_EQ(r.prediction_categories[i], "shelf");
    // Among the instances of incomplete categories, the shelf's is the first.
    EXPECT_EQ(r.predictions[i].instance, 0);
  }

  // With the setting incomplete, its partial instance predicts the cup.
  planner = {};
  planner.finds = {true};
  SearchStepOptions strict = WithPlaces(false);
  strict.judge.min_confidence = 1.5;
  const SearchStepResult sought =
      SearchStep({"setting", "shelf"}, instances, found, strict, planner.Fn(), demonstrations.Fn());
  EXPECT_TRUE(std::any_of(sought.predictions.begin(), sought.predictions.end(),
                          [](const PredictedPose& p) { return p.type == "Cup"; }));
}

TEST_F(SearchStepTest, CompleteCategoriesAloneLeaveNoSource) {
  SearchStepOptions options = WithPlaces(false);
  const SearchStepResult r = Step({"setting"}, kSetting, options);
  EXPECT_TRUE(r.judgement.done);
  EXPECT_TRUE(r.predictions.empty());
  // No source at all, rather than sources with nothing missing.
  EXPECT_EQ(r.view.nbv.reason, kNotRecognized);
}

TEST_F(SearchStepTest, PredictsWithTheSeedPlusTheStep) {
  const std::vector<ObjectObservation> found = Objects({"Plate", "Fork"});
  const std::vector<CategoryInstance> instances = Recognized(found);
  ASSERT_FALSE(instances.empty());
  ASSERT_EQ(instances[0].category, "setting");
  std::vector<PredictionSource> sources;
  for (const CategoryInstance& c : instances) sources.push_back({c.model, c.instance});
  auto predicted = [&](std::uint64_t seed) {
    PredictionOptions prediction;
    prediction.pose_budget = 40;
    prediction.seed = seed;
    return PredictPoses(sources, found, prediction);
  };
  auto same = [](const std::vector<PredictedPose>& a, const std::vector<PredictedPose>& b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](auto& x, auto& y) {
             return x.type == y.type && x.T_world_object.isApprox(y.T_world_object, 1e-12);
           });
  };
  ASSERT_FALSE(same(predicted(8), predicted(5)));  // the seed matters

  SearchStepOptions options = WithPlaces(false);
  options.seed = 5;
  options.step = 3;
  planner.finds = {true, true};
  const SearchStepResult r =
      SearchStep({"setting"}, instances, found, options, planner.Fn(), demonstrations.Fn());
  EXPECT_TRUE(same(r.predictions, predicted(8)));
  options.step = 0;
  const SearchStepResult first =
      SearchStep({"setting"}, instances, found, options, planner.Fn(), demonstrations.Fn());
  EXPECT_TRUE(same(first.predictions, predicted(5)));
}

TEST_F(SearchStepTest, StopsAtACategoryWhoseDemonstrationsCannotBeRead) {
  demonstrations.of.erase("setting");
  planner.finds = {false};
  const SearchStepResult r = Step({"shelf", "setting"}, {}, WithPlaces());
  EXPECT_EQ(r.unavailable_category, "setting");
  EXPECT_EQ(demonstrations.asked, (std::vector<std::string>{"shelf", "setting"}));
  EXPECT_TRUE(planner.calls.empty());
}

}  // namespace
}  // namespace sightline::core
