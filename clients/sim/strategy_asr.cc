#include "clients/sim/strategy_asr.h"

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
  for (const Box& box : env.furniture) {
    if (box.IsWall()) continue;  // walls are no surfaces
    v1::Furniture& f = *request.add_furniture();
    f.mutable_center()->set_x(box.centre.x());
    f.mutable_center()->set_y(box.centre.y());
    f.mutable_center()->set_z(box.centre.z());
    f.set_yaw_rad(box.yaw);
    f.mutable_size()->set_x(box.size.x());
    f.mutable_size()->set_y(box.size.y());
    f.mutable_size()->set_z(box.size.z());
  }
  // The coverage views so far, so that the session does not send the robot
  // back to them (one the base could not reach saw nothing).
  for (const ViewRecord& record : episode.views())
    if (record.reachable) *request.add_searched_views() = Episode::ViewMessage(record);
  return request;
}

EpisodeResult RunAsr(Episode& episode, ServerClient& client, const SearchGoal& goal,
                     const StrategyOptions& options) {
  EpisodeResult result;
  v1::SearchSession session = client.StartSearch(StartRequest(episode, goal));
  result.session_id = session.id();
  if (options.on_session) options.on_session(session.id());
  bool complete = session.complete();
  while (!complete) {
    if (static_cast<int>(episode.views().size()) >= options.max_views) {
      result.stop_reason = "view budget used up";
      break;
    }
    v1::NextViewRequest request;
    request.set_session_id(session.id());
    *request.mutable_robot() = episode.robot();
    const v1::NextBestViewResponse next = client.NextView(request);
    result.direct_search = result.direct_search || next.direct();
    if (!next.found()) {
      // search.md §5.1: the direct search ends the search with nowhere left
      // to look.
      result.stop_reason = next.reason();
      break;
    }
    // The direct search's view looks for every sought type, not for its
    // hypotheses' stand-in type.
    v1::View planned = next.view();
    if (next.direct()) {
      planned.clear_object_types();
      for (const std::string& type : goal.types) planned.add_object_types(type);
    }
    const auto& types = planned.object_types();
    ViewRecord& record = episode.TakeView(planned.robot(), {types.begin(), types.end()},
                                          next.direct()         ? "direct"
                                          : next.demonstrated() ? "demonstrated"
                                                                : "asr");
    record.planned = PlannedBy{next.rating(), next.covered_poses()};
    v1::ReportDetectionsRequest report;
    report.set_session_id(session.id());
    // A view the base cannot reach is reported as planned and empty, so the
    // session rules it out instead of proposing it again.
    *report.mutable_view() = record.reachable ? Episode::ViewMessage(record) : planned;
    for (const DetectedObject& object : record.detections)
      *report.add_objects() = Episode::Observation(object);
    const v1::ReportDetectionsResponse reported = client.ReportDetections(report);
    complete = reported.complete();
    NoteBest(record, {reported.instances().begin(), reported.instances().end()});
    episode.Publish();
  }

  session = client.GetSearch(result.session_id);
  const Judgement judgement = Judge(goal, {session.instances().begin(), session.instances().end()});
  result.complete = complete;
  if (complete) result.stop_reason = "sought scenes complete";
  result.best = judgement.best;
  result.complete_categories = judgement.complete;
  result.predictions.assign(session.predictions().begin(), session.predictions().end());
  if (result.direct_search) {
    // The server's hypotheses (on the furniture sent, as direct's), as its
    // session's views covered them: for the picture and the share seen.
    DirectPlan direct(episode.world().env, goal);
    for (int i = 0; i < session.searched_views_size(); ++i)
      direct.Cover(ToIsometry(session.searched_views(i).camera_pose()), i + 1);
    result.hypotheses = direct.hypotheses();
  }
  if (!complete) client.EndSearch(result.session_id);
  return result;
}

}  // namespace sightline::sim
