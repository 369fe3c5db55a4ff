#include "core/search/search_step.h"

#include <algorithm>
#include <utility>

#include "core/pose_prediction/pose_predictor.h"

namespace sightline::core {

Judgement JudgeCategories(const std::vector<std::string>& categories,
                          const std::vector<CategoryInstance>& instances,
                          const JudgeOptions& options) {
  Judgement judgement;
  for (const std::string& category : categories) {
    const auto best =
        std::find_if(instances.begin(), instances.end(),
                     [&](const CategoryInstance& c) { return c.category == category; });
    if (best == instances.end()) {
      judgement.best.push_back(-1);
      continue;
    }
    judgement.best.push_back(static_cast<int>(best - instances.begin()));
    if (best->instance.missing.empty() &&
        best->instance.confidence >= options.min_confidence - 1e-9)
      judgement.complete.insert(category);
  }
  judgement.done = options.completion == Completion::kAnyCategory
                       ? !judgement.complete.empty()
                       : judgement.complete.size() == categories.size();
  return judgement;
}

namespace {

// Predictions, then demonstrated places (SearchStep without the direct search).
SearchStepResult InformedStep(const std::vector<std::string>& categories,
                              const std::vector<CategoryInstance>& instances,
                              const std::vector<ObjectObservation>& found,
                              const SearchStepOptions& options, const ViewPlanner& plan,
                              const DemonstratedSource& demonstrated) {
  SearchStepResult result;
  result.judgement = JudgeCategories(categories, instances, options.judge);
  const std::set<std::string>& complete = result.judgement.complete;

  // Complete categories need no more looking.
  std::vector<PredictionSource> sources;
  std::vector<std::string> source_category;
  for (const CategoryInstance& c : instances) {
    if (complete.count(c.category) > 0) continue;
    sources.push_back({c.model, c.instance});
    source_category.push_back(c.category);
  }
  PredictionOptions prediction;
  prediction.pose_budget = options.pose_budget;
  prediction.seed = options.seed + static_cast<std::uint64_t>(options.step);
  result.predictions = PredictPoses(sources, found, prediction);
  for (const PredictedPose& pose : result.predictions)
    result.prediction_categories.push_back(source_category[pose.instance]);
  if (!result.predictions.empty()) {
    result.view = plan(result.predictions);
    if (result.view.nbv.found) return result;
  }

  std::vector<PredictedPose> places;
  std::vector<std::string> place_categories;
  if (options.search_demonstrated_places) {
    std::vector<std::string> incomplete;
    for (const std::string& category : categories)
      if (complete.count(category) == 0) incomplete.push_back(category);
    for (const std::string& category : incomplete) {
      const auto objects = demonstrated(category);
      if (objects == nullptr) {
        result.unavailable_category = category;
        return result;
      }
      for (PredictedPose& place :
           DemonstratedPlaces(*objects, found,
                              static_cast<std::size_t>(options.pose_budget) / incomplete.size())) {
        places.push_back(std::move(place));
        place_categories.push_back(category);
      }
    }
  }
  if (!places.empty()) {
    PlannedView on_places = plan(places);
    // No view on the predictions was found: one on the places replaces it
    // only if found there, or if nothing was predicted.
    if (on_places.nbv.found || result.predictions.empty()) {
      result.view = std::move(on_places);
      result.demonstrated = result.view.nbv.found;
      result.predictions = std::move(places);
      result.prediction_categories = std::move(place_categories);
    }
    return result;
  }
  if (result.predictions.empty()) {
    result.view.nbv.reason =
        sources.empty() ? "no predictions: no sought scene has been recognized yet; search without "
                          "guidance (e.g. a coverage pattern) until an object of one is found"
                        : "no predictions: the recognized scenes have no missing object left";
  }
  return result;
}

}  // namespace

SearchStepResult SearchStep(const std::vector<std::string>& categories,
                            const std::vector<CategoryInstance>& instances,
                            const std::vector<ObjectObservation>& found,
                            const SearchStepOptions& options, const ViewPlanner& plan,
                            const DemonstratedSource& demonstrated, const DirectPlanner& direct) {
  SearchStepResult result = InformedStep(categories, instances, found, options, plan, demonstrated);
  if (result.view.nbv.found || result.judgement.done || !result.unavailable_category.empty() ||
      !options.direct_search || !direct)
    return result;
  result.view = direct();
  result.demonstrated = false;
  result.direct = true;
  return result;
}

}  // namespace sightline::core
