#include "clients/sim/search_goal.h"

#include <algorithm>
#include <set>

namespace sightline::sim {

SearchGoal GoalFromModels(const std::vector<v1::SceneModel>& models) {
  if (models.empty()) throw std::runtime_error("the server has no models: nothing to search for");
  SearchGoal goal;
  std::set<std::string> types;
  for (const v1::SceneModel& model : models) {
    goal.categories.push_back(model.name());
    for (const v1::ModelObject& object : model.objects()) types.insert(object.type());
  }
  goal.types.assign(types.begin(), types.end());
  return goal;
}

Judgement Judge(const SearchGoal& goal, const std::vector<v1::SceneInstance>& instances) {
  Judgement judgement;
  for (const std::string& category : goal.categories) {
    const v1::SceneInstance* best = nullptr;
    for (const v1::SceneInstance& instance : instances)
      if (instance.category() == category && (!best || instance.confidence() > best->confidence()))
        best = &instance;
    if (!best) continue;
    judgement.best.push_back(*best);
    if (best->missing_objects().empty() && best->confidence() >= goal.min_confidence - 1e-9)
      judgement.complete.push_back(category);
  }
  judgement.done = goal.completion == v1::ALL_CATEGORIES
                       ? judgement.complete.size() == goal.categories.size()
                       : !judgement.complete.empty();
  return judgement;
}

Judgement RecognizeAndJudge(ServerClient& client, const SearchGoal& goal,
                            const std::vector<v1::ObjectObservation>& objects) {
  if (objects.empty()) return Judge(goal, {});
  v1::RecognizeRequest request;
  for (const auto& object : objects) *request.add_objects() = object;
  for (const auto& category : goal.categories) request.add_categories(category);
  const v1::RecognizeResponse response = client.Recognize(request);
  return Judge(goal, {response.instances().begin(), response.instances().end()});
}

}  // namespace sightline::sim
