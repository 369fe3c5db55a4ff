#include "clients/sim/strategy.h"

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

v1::RobotModel RobotModelMessage(const Environment& env) {
  v1::RobotModel robot;
  robot.set_pan_min_deg(env.robot.pan_min_deg);
  robot.set_pan_max_deg(env.robot.pan_max_deg);
  robot.set_tilt_min_deg(env.robot.tilt_min_deg);
  robot.set_tilt_max_deg(env.robot.tilt_max_deg);
  *robot.mutable_base_to_pan_tilt() = Vector(env.robot.base_to_pan_tilt);
  robot.set_clearance(env.grid->clearance());
  return robot;
}

v1::CameraModel CameraMessage(const Environment& env, const std::vector<std::string>& types) {
  v1::CameraModel camera;
  camera.set_fov_x_deg(env.camera.fov_x_deg);
  camera.set_fov_y_deg(env.camera.fov_y_deg);
  camera.set_near(env.camera.near);
  camera.set_far(env.camera.far);
  for (const Eigen::Vector3d& lens : env.camera.lenses) *camera.add_lenses() = Vector(lens);
  for (const std::string& type : types) {
    const auto model = env.types.find(type);
    if (model == env.types.end() || model->second.corners.empty()) continue;
    double radius = 0;
    for (const Eigen::Vector3d& corner : model->second.corners)
      radius = std::max(radius, corner.norm());
    (*camera.mutable_object_radius())[type] = radius;
  }
  return camera;
}

void NoteBest(ViewRecord& record, const std::vector<v1::SceneInstance>& instances) {
  for (const v1::SceneInstance& instance : instances) {
    if (record.best_category.empty() || instance.confidence() > record.best_confidence) {
      record.best_category = instance.category();
      record.best_confidence = instance.confidence();
    }
  }
}

bool JudgeView(Episode& episode, ViewRecord& record, ServerClient& client, const SearchGoal& goal,
               Judgement& judgement, EpisodeResult& result) {
  if (record.new_objects > 0)
    judgement = RecognizeAndJudge(client, goal, episode.FoundObservations());
  NoteBest(record, judgement.best);
  episode.Publish();
  if (!judgement.done) return false;
  result.complete = true;
  result.stop_reason = "sought scenes complete";
  return true;
}

}  // namespace sightline::sim
