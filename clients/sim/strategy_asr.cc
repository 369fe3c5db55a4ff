#include "clients/sim/strategy_asr.h"

#include <optional>

#include "clients/sim/direct_plan.h"

namespace sightline::sim {

v1::StartSearchRequest StartRequest(const Episode& episode, const SearchGoal& goal) {
  const Environment& env = episode.world().env;
  v1::StartSearchRequest request;
  for (const std::string& category : goal.categories) request.add_categories(category);
  request.set_environment(goal.environment);
  *request.mutable_robot_model() = RobotModelMessage(env);
  *request.mutable_camera() = CameraMessage(env, goal.types);
  *request.mutable_robot() = episode.robot();
  request.set_min_confidence(goal.min_confidence);
  request.set_completion(goal.completion);
  request.set_seed(goal.seed);
  for (const auto& object : episode.FoundObservations()) *request.add_objects() = object;
  request.set_search_demonstrated_places(goal.demonstrated_places);
  // The coverage views so far, so that the session does not send the robot
  // back to them (one the base could not reach saw nothing).
  for (const ViewRecord& record : episode.views())
    if (record.reachable) *request.add_searched_views() = Episode::ViewMessage(record);
  return request;
}

EpisodeResult RunAsr(Episode& episode, ServerClient& client, const SearchGoal& goal,
                     const StrategyOptions& options) {
  EpisodeResult result;
  DirectPlan direct(episode.world().env, goal);
  auto budget_left = [&] { return static_cast<int>(episode.views().size()) < options.max_views; };
  // The direct search's next view, after covering what every view so far
  // saw (the session's views cover its hypotheses too); found false when
  // every place it can reach is seen.
  auto direct_view = [&](const std::string& phase) -> std::optional<v1::NextBestViewResponse> {
    direct.CoverViews(episode);
    result.direct_search = true;
    v1::NextBestViewResponse next = direct.Next(client, episode.robot());
    if (!next.found()) return std::nullopt;
    ViewRecord& record = episode.TakeView(next.view().robot(), goal.types, phase);
    record.planned = PlannedBy{next.rating(), next.covered_poses()};
    if (!record.reachable) direct.Cover(ToIsometry(next.view().camera_pose()), record.index);
    return next;
  };

  // Uninformed start until the first object of a sought scene is seen,
  // unless the server can guide from the demonstrated places right away.
  while (!goal.demonstrated_places && episode.found().empty()) {
    if (!budget_left()) {
      result.stop_reason = "view budget used up before any object was found";
      result.hypotheses = direct.hypotheses();
      return result;
    }
    if (!direct_view("direct")) {
      result.stop_reason = "every reachable place seen; no object found";
      result.hypotheses = direct.hypotheses();
      return result;
    }
    episode.Publish();
  }

  v1::SearchSession session = client.StartSearch(StartRequest(episode, goal));
  result.session_id = session.id();
  bool complete = session.complete();
  bool guided = true;
  std::string no_view_reason;
  while (!complete) {
    if (!budget_left()) {
      result.stop_reason = "view budget used up";
      break;
    }
    v1::ReportDetectionsRequest report;
    report.set_session_id(session.id());
    ViewRecord* record = nullptr;
    if (guided) {
      v1::NextViewRequest request;
      request.set_session_id(session.id());
      *request.mutable_robot() = episode.robot();
      const v1::NextBestViewResponse next = client.NextView(request);
      if (!next.found()) {
        guided = false;  // search.md §5.1: back to the direct search
        no_view_reason = next.reason();
        continue;
      }
      const auto& types = next.view().object_types();
      record = &episode.TakeView(next.view().robot(), {types.begin(), types.end()},
                                 next.demonstrated() ? "demonstrated" : "asr");
      record->planned = PlannedBy{next.rating(), next.covered_poses()};
      // A view the base cannot reach is reported as planned and empty, so
      // the session rules it out instead of proposing it again.
      *report.mutable_view() = record->reachable ? Episode::ViewMessage(*record) : next.view();
    } else {
      const auto next = direct_view("fallback");
      if (!next) {
        // search.md §5.1: the direct search ends with nowhere left to search.
        result.stop_reason = "every reachable place seen (" + no_view_reason + ")";
        break;
      }
      record = &episode.last();
      v1::View planned = next->view();  // searched for the sought types, not the hypotheses'
      planned.clear_object_types();
      for (const std::string& type : goal.types) planned.add_object_types(type);
      *report.mutable_view() = record->reachable ? Episode::ViewMessage(*record) : planned;
    }
    for (const DetectedObject& object : record->detections)
      *report.add_objects() = Episode::Observation(object);
    const v1::ReportDetectionsResponse reported = client.ReportDetections(report);
    complete = reported.complete();
    NoteBest(*record, {reported.instances().begin(), reported.instances().end()});
    episode.Publish();
    if (!guided && reported.new_objects() > 0) guided = true;
  }

  session = client.GetSearch(result.session_id);
  const Judgement judgement = Judge(goal, {session.instances().begin(), session.instances().end()});
  result.complete = complete;
  if (complete) result.stop_reason = "sought scenes complete";
  result.best = judgement.best;
  result.complete_categories = judgement.complete;
  result.predictions.assign(session.predictions().begin(), session.predictions().end());
  direct.CoverViews(episode);
  result.hypotheses = direct.hypotheses();
  if (!complete) client.EndSearch(result.session_id);
  return result;
}

}  // namespace sightline::sim
