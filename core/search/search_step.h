#pragma once
// The policy of a search session (search.md §5): which sought scenes are
// complete, and where to look next. A step predicts the missing objects of
// the incomplete scenes and plans a view on them; failing that, it looks
// where the missing objects stood in the demonstrations. Planning and the
// demonstrations are the caller's (a map, a store): the step asks for them
// only when it needs them.

#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/next_best_view/next_best_view.h"
#include "core/pose_prediction/pose_predictor.h"
#include "core/predicted_pose.h"
#include "core/scene_instance.h"
#include "core/scene_model.h"
#include "core/scene_object.h"
#include "core/search/demonstrated_places.h"

namespace sightline::core {

enum class Completion {
  kAllCategories,  // every sought category complete
  kAnyCategory,    // one of them is enough
};

struct JudgeOptions {
  // A category is complete when its best instance has every object and at
  // least this confidence (less 1e-9, for rounding). 0.85: the original's
  // story 1.
  double min_confidence = 0.85;
  Completion completion = Completion::kAllCategories;
};

// A recognized instance of a sought category.
struct CategoryInstance {
  std::string category;               // the sought category (the model's name)
  const SceneModel* model = nullptr;  // what it was recognized with; read by prediction
  SceneInstance instance;
};

struct Judgement {
  std::vector<int> best;           // per sought category, its best instance's index; -1: none
  std::set<std::string> complete;  // the complete categories
  bool done = false;               // the search is complete by the completion rule
};

// Judges `categories` by `instances`, best first (as recognition returns
// them): a category's best instance is its first. A category without an
// instance is incomplete.
Judgement JudgeCategories(const std::vector<std::string>& categories,
                          const std::vector<CategoryInstance>& instances,
                          const JudgeOptions& options);

struct SearchStepOptions {
  JudgeOptions judge;
  // Poses predicted per step; demonstrated places share it evenly over the
  // incomplete categories.
  int pose_budget = PredictionOptions{}.pose_budget;
  // Prediction draws with seed + step: a fresh draw per step, the same for
  // the same session wherever it is computed.
  std::uint64_t seed = 1;
  int step = 0;  // views requested before this one
  bool search_demonstrated_places = false;
  // With no view on predictions or demonstrated places, plan one with the
  // uninformed direct search (core/search/direct_search.h).
  bool direct_search = false;
};

// A view planned on predictions, and how many of them the searched views
// left active.
struct PlannedView {
  NbvResult nbv;
  int active_poses = 0;
};

// Plans a view on `poses` (the caller's map, robot and searched views).
using ViewPlanner = std::function<PlannedView(const std::vector<PredictedPose>& poses)>;
// The demonstrated objects of a sought category; nullptr if they cannot be
// had (the caller keeps why).
using DemonstratedSource =
    std::function<std::shared_ptr<const std::vector<DemonstratedObject>>(const std::string&)>;
// Plans the direct search's view (the caller's hypotheses, covered by its
// searched views).
using DirectPlanner = std::function<PlannedView()>;

struct SearchStepResult {
  Judgement judgement;
  // What the view was planned on, for the session to keep: predictions
  // (PredictedPose::instance indexes the instances of incomplete categories,
  // in order) or demonstrated places (instance -1).
  std::vector<PredictedPose> predictions;
  std::vector<std::string> prediction_categories;  // per prediction
  // The view to take, or why there is none.
  PlannedView view;
  bool demonstrated = false;  // the view found looks at demonstrated places
  bool direct = false;        // the direct search planned the view (or found none)
  // Set when `demonstrated` returned nullptr for this category: the step
  // stopped there and the rest of the result is not to be used.
  std::string unavailable_category;
};

// Judges, then plans on the predicted missing objects of incomplete categories; with no view
// found (or nothing predicted) and search_demonstrated_places, plans on their demonstrated
// places, kept if a view is found there or nothing was predicted. `plan` runs at most twice.
// Still no view and direct_search: `direct`'s view, found or not (search.md §5.1: the
// direct search resumes when no prediction is left, and ends the search when it has
// nowhere left to look); the predictions stay those tried.
SearchStepResult SearchStep(const std::vector<std::string>& categories,
                            const std::vector<CategoryInstance>& instances,
                            const std::vector<ObjectObservation>& found,
                            const SearchStepOptions& options, const ViewPlanner& plan,
                            const DemonstratedSource& demonstrated,
                            const DirectPlanner& direct = {});

}  // namespace sightline::core
