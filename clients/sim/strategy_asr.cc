#include "clients/sim/strategy_asr.h"

#include <algorithm>

namespace sightline::sim {
namespace {

v1::Vector3 Vector(const Eigen::Vector3d& v) {
  v1::Vector3 out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

}  // namespace

v1::StartSearchRequest StartRequest(const Episode& episode, const SearchGoal& goal) {
  const Environment& env = episode.world().env;
  v1::StartSearchRequest request;
  for (const std::string& category : goal.categories) request.add_categories(category);
  request.set_environment(goal.environment);
  v1::RobotModel& robot = *request.mutable_robot_model();
  robot.set_pan_min_deg(env.robot.pan_min_deg);
  robot.set_pan_max_deg(env.robot.pan_max_deg);
  robot.set_tilt_min_deg(env.robot.tilt_min_deg);
  robot.set_tilt_max_deg(env.robot.tilt_max_deg);
  *robot.mutable_base_to_pan_tilt() = Vector(env.robot.base_to_pan_tilt);
  robot.set_clearance(env.grid->clearance());
  v1::CameraModel& camera = *request.mutable_camera();
  camera.set_fov_x_deg(env.camera.fov_x_deg);
  camera.set_fov_y_deg(env.camera.fov_y_deg);
  camera.set_near(env.camera.near);
  camera.set_far(env.camera.far);
  for (const Eigen::Vector3d& lens : env.camera.lenses) *camera.add_lenses() = Vector(lens);
  // Perception needs every corner in view; tell the server each type's size.
  for (const std::string& type : goal.types) {
    const auto model = env.types.find(type);
    if (model == env.types.end() || model->second.corners.empty()) continue;
    double radius = 0;
    for (const Eigen::Vector3d& corner : model->second.corners)
      radius = std::max(radius, corner.norm());
    (*camera.mutable_object_radius())[type] = radius;
  }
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
  CoveragePlan plan(*episode.world().env.grid, episode.robot(), options.coverage);
  auto budget_left = [&] { return static_cast<int>(episode.views().size()) < options.max_views; };

  // Uninformed start until the first object of a sought scene is seen,
  // unless the server can guide from the demonstrated places right away.
  while (!goal.demonstrated_places && episode.found().empty()) {
    if (!budget_left()) {
      result.stop_reason = "view budget used up before any object was found";
      return result;
    }
    const auto target = plan.Next(episode.robot());
    if (!target) {
      result.stop_reason = "nowhere left to search; no object found";
      return result;
    }
    episode.TakeView(*target, goal.types, "coverage");
    episode.Publish();
  }

  v1::SearchSession session = client.StartSearch(StartRequest(episode, goal));
  result.session_id = session.id();
  if (options.on_session) options.on_session(session.id());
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
        guided = false;  // search.md §5.1: back to the direct (coverage) search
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
      const auto target = plan.Next(episode.robot());
      if (!target) {
        result.stop_reason = "nowhere left to search (" + no_view_reason + ")";
        break;
      }
      record = &episode.TakeView(*target, goal.types, "fallback");
      *report.mutable_view() = Episode::ViewMessage(*record);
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
  if (!complete) client.EndSearch(result.session_id);
  return result;
}

}  // namespace sightline::sim
