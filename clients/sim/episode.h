#pragma once
// One search episode of the simulated robot: where it is, what it has found,
// and the record of every view it took. Strategies decide where to look;
// the episode moves the robot there and looks (no server involved).

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clients/sim/perception.h"
#include "clients/sim/robot.h"
#include "clients/sim/world.h"

namespace sightline::sim {

struct DetectedObject {
  std::string type;
  std::string id;
  Eigen::Isometry3d T_world_object;  // as reported (with noise, if any)
};

// What the server said about a view it planned.
struct PlannedBy {
  v1::ViewRating rating;
  int covered_poses = 0;
};

struct ViewRecord {
  int index = 0;  // 1-based
  // "coverage", "asr", "demonstrated" (the server's view of demonstrated
  // places), "fallback" (coverage after "no view is worth it")
  std::string phase;
  v1::RobotState from;
  v1::RobotState target;  // where the strategy wanted it
  v1::RobotState robot;   // where it took the view: the target if reachable, else `from`
  bool reachable = true;
  std::vector<Eigen::Vector2d> path;  // the base's way here (empty if it did not move)
  double travel = 0;                  // metres driven for this view
  double seconds = 0;                 // simulated time of this view
  ViewTime time;                      // ... and where it went
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<std::string> types;  // searched
  std::vector<DetectedObject> detections;
  int new_objects = 0;  // detections of objects not found before
  std::optional<PlannedBy> planned;
  std::string best_category;  // after this view
  double best_confidence = 0;
  int found_total = 0;
};

class Episode {
 public:
  Episode(const World& world, PerceptionOptions perception, MotionModel motion,
          v1::RobotState start);

  // Drives to `target` and looks for `types` there; appends the record and
  // returns it. An unreachable target leaves the robot where it is, detects
  // nothing and is still counted as a view.
  ViewRecord& TakeView(const v1::RobotState& target, const std::vector<std::string>& types,
                       const std::string& phase);

  // The view as the API describes it: where the robot stood, its camera pose
  // and the searched types.
  static v1::View ViewMessage(const ViewRecord& record);
  static v1::ObjectObservation Observation(const DetectedObject& object);

  // Called by the strategy once it has filled in the server's part of the
  // last record; prints the progress line, for instance.
  void Publish() {
    if (on_view && !views_.empty()) on_view(views_.back());
  }
  std::function<void(const ViewRecord&)> on_view;

  const World& world() const { return world_; }
  const v1::RobotState& robot() const { return robot_; }
  const std::vector<ViewRecord>& views() const { return views_; }
  ViewRecord& last() { return views_.back(); }
  // Every object found so far, once per (type, id), with its latest pose.
  const std::vector<DetectedObject>& found() const { return found_; }
  std::vector<v1::ObjectObservation> FoundObservations() const;
  bool IsFound(const std::string& type, const std::string& id) const;
  double travel() const { return travel_; }
  double seconds() const { return seconds_; }
  const ViewTime& time() const { return time_; }

 private:
  const World& world_;
  Perception perception_;
  MotionModel motion_;
  v1::RobotState robot_;
  std::vector<ViewRecord> views_;
  std::vector<DetectedObject> found_;
  double travel_ = 0;
  double seconds_ = 0;
  ViewTime time_;
};

}  // namespace sightline::sim
