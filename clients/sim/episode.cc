#include "clients/sim/episode.h"

#include <algorithm>

namespace sightline::sim {

Episode::Episode(const World& world, PerceptionOptions perception, MotionModel motion,
                 v1::RobotState start)
    : world_(world), perception_(world.env, perception), motion_(motion), robot_(start) {}

ViewRecord& Episode::TakeView(const v1::RobotState& target, const std::vector<std::string>& types,
                              const std::string& phase) {
  ViewRecord& record = views_.emplace_back();
  record.index = static_cast<int>(views_.size());
  record.phase = phase;
  record.from = robot_;
  record.target = target;
  record.types = types;
  const Move move =
      PlanMove(*world_.env.grid, motion_, robot_, target, static_cast<int>(types.size()));
  record.reachable = move.reachable;
  if (move.reachable) {
    robot_ = target;
    record.path = move.path.points;
    record.travel = move.path.length;
    record.seconds = move.seconds;
    record.time = move.time;
  }
  record.robot = robot_;
  record.T_world_camera = CameraPose(world_.env.robot, robot_);
  if (move.reachable) {
    for (const Detection& d : perception_.Detect(record.T_world_camera, types, world_.objects)) {
      DetectedObject object{d.object->type, d.object->id, d.T_world_object_reported};
      record.detections.push_back(object);
      auto known = std::find_if(found_.begin(), found_.end(), [&](const DetectedObject& f) {
        return f.type == object.type && f.id == object.id;
      });
      if (known == found_.end()) {
        found_.push_back(object);
        ++record.new_objects;
      } else {
        known->T_world_object = object.T_world_object;
      }
    }
  }
  travel_ += record.travel;
  seconds_ += record.seconds;
  time_ += record.time;
  record.found_total = static_cast<int>(found_.size());
  return record;
}

v1::View Episode::ViewMessage(const ViewRecord& record) {
  v1::View view;
  *view.mutable_robot() = record.robot;
  *view.mutable_camera_pose() = ToPose(record.T_world_camera);
  for (const std::string& type : record.types) view.add_object_types(type);
  return view;
}

v1::ObjectObservation Episode::Observation(const DetectedObject& object) {
  v1::ObjectObservation observation;
  observation.set_type(object.type);
  observation.set_id(object.id);
  *observation.mutable_pose() = ToPose(object.T_world_object);
  return observation;
}

std::vector<v1::ObjectObservation> Episode::FoundObservations() const {
  std::vector<v1::ObjectObservation> observations;
  for (const DetectedObject& object : found_) observations.push_back(Observation(object));
  return observations;
}

bool Episode::IsFound(const std::string& type, const std::string& id) const {
  return std::any_of(found_.begin(), found_.end(),
                     [&](const DetectedObject& f) { return f.type == type && f.id == id; });
}

}  // namespace sightline::sim
