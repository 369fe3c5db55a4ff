#include "clients/sim/report.h"

#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>
#include <utility>

namespace sightline::sim {
namespace {

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

int SoughtPresent(const Episode& episode, const SearchGoal& goal) {
  return static_cast<int>(std::count_if(
      episode.world().objects.begin(), episode.world().objects.end(), [&](const WorldObject& o) {
        return std::binary_search(goal.types.begin(), goal.types.end(), o.type);
      }));
}

// The view after which every object of a sought type in the world had been
// detected; 0 if that never happened.
int AllSoughtFoundView(const Episode& episode, const SearchGoal& goal) {
  const int present = SoughtPresent(episode, goal);
  if (present == 0) return 0;
  std::set<std::pair<std::string, std::string>> seen;
  for (const ViewRecord& v : episode.views()) {
    for (const DetectedObject& d : v.detections)
      if (std::binary_search(goal.types.begin(), goal.types.end(), d.type))
        seen.emplace(d.type, d.id);
    if (static_cast<int>(seen.size()) >= present) return v.index;
  }
  return 0;
}

// Per sought category not complete, the objects its best instance misses
// (or that none of its objects was found): what the robot knows is missing.
nlohmann::json Missing(const SearchGoal& goal, const EpisodeResult& result) {
  nlohmann::json missing = nlohmann::json::array();
  for (const std::string& category : goal.categories) {
    if (std::find(result.complete_categories.begin(), result.complete_categories.end(), category) !=
        result.complete_categories.end())
      continue;
    const auto best =
        std::find_if(result.best.begin(), result.best.end(),
                     [&](const v1::SceneInstance& i) { return i.category() == category; });
    nlohmann::json objects = nlohmann::json::array();
    if (best != result.best.end())
      for (const v1::ObjectRef& o : best->missing_objects())
        objects.push_back(o.id().empty() ? o.type() : o.type() + " " + o.id());
    missing.push_back(
        {{"category", category}, {"recognized", best != result.best.end()}, {"objects", objects}});
  }
  return missing;
}

}  // namespace

std::string ProgressLine(const ViewRecord& record, int objects_present) {
  std::string line = "view " + std::to_string(record.index) + "  found " +
                     std::to_string(record.found_total) + "/" + std::to_string(objects_present);
  line += "  best " + (record.best_category.empty()
                           ? std::string("-")
                           : record.best_category + " " + Fixed(record.best_confidence, 2));
  line += "  utility " + (record.planned ? Fixed(record.planned->rating.utility(), 1) : "-");
  line += "  travel " + Fixed(record.travel, 1) + " m";
  if (!record.reachable) line += "  (unreachable)";
  line += "  [" + record.phase + "]";
  return line;
}

nlohmann::json StateJson(const v1::RobotState& s) {
  return {{"x", s.x()},
          {"y", s.y()},
          {"yaw_deg", s.yaw_deg()},
          {"pan_deg", s.pan_deg()},
          {"tilt_deg", s.tilt_deg()}};
}

nlohmann::json PoseJson(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Quaterniond q(T.rotation());
  return {{"position", {p.x(), p.y(), p.z()}}, {"orientation", {q.w(), q.x(), q.y(), q.z()}}};
}

Eigen::Isometry3d PoseFromJson(const nlohmann::json& pose) {
  const auto& p = pose.at("position");
  const auto& q = pose.at("orientation");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  T.linear() = Eigen::Quaterniond(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                  q[3].get<double>())
                   .normalized()
                   .toRotationMatrix();
  return T;
}

nlohmann::json SummaryJson(const Episode& episode, const SearchGoal& goal,
                           const EpisodeResult& result, const EpisodeInfo& info) {
  int first_object_view = 0;
  for (const ViewRecord& v : episode.views())
    if (v.found_total > 0) {
      first_object_view = v.index;
      break;
    }
  nlohmann::json best = nlohmann::json::array();
  for (const v1::SceneInstance& instance : result.best)
    best.push_back({{"category", instance.category()},
                    {"confidence", instance.confidence()},
                    {"missing", instance.missing_objects_size()}});
  const ViewTime& time = episode.time();
  nlohmann::json direct = nullptr;
  if (result.direct_search) {
    const core::DirectSearchProgress progress = core::Progress(result.hypotheses);
    direct = {{"hypotheses", progress.hypotheses},   {"covered", progress.covered},
              {"unreachable", progress.unreachable}, {"places", progress.places},
              {"places_seen", progress.places_seen}, {"share_seen", progress.ShareSeen()}};
  }
  const int sought_found = static_cast<int>(
      std::count_if(episode.found().begin(), episode.found().end(), [&](const DetectedObject& o) {
        return std::binary_search(goal.types.begin(), goal.types.end(), o.type);
      }));
  return {{"strategy", info.strategy},
          {"world", info.world},
          {"start", info.start},
          {"seed", info.seed},
          {"views", episode.views().size()},
          {"first_object_view", first_object_view},
          {"all_sought_found_view", AllSoughtFoundView(episode, goal)},
          {"travel_m", episode.travel()},
          {"simulated_s", episode.seconds()},
          {"simulated_time",
           {{"travel_s", time.travel},
            {"turn_s", time.turn},
            {"pan_tilt_s", time.pan_tilt},
            {"detection_s", time.detection}}},
          {"server_s", info.server_seconds},
          {"objects_found", episode.found().size()},
          {"objects_present", episode.world().objects.size()},
          {"sought_objects_found", sought_found},
          {"sought_objects_present", SoughtPresent(episode, goal)},
          {"complete", result.complete},
          {"complete_categories", result.complete_categories},
          {"best", best},
          {"noise",
           {{"position", info.perception.sigma_position},
            {"angle", info.perception.sigma_angle},
            {"miss_probability", info.perception.miss_probability},
            {"occlusion", info.perception.occlusion}}},
          {"missing", Missing(goal, result)},
          {"direct_search", direct},
          {"stop_reason", result.stop_reason},
          {"session_id", result.session_id}};
}

std::string SummaryText(const nlohmann::json& s) {
  std::ostringstream out;
  out << "strategy " << s.at("strategy").get<std::string>() << ", world "
      << s.at("world").get<std::string>() << ", start " << s.at("start") << ", seed "
      << s.at("seed") << "\n";
  // Simulated time first: what a robot owner pays (docs/sim.md, the model).
  const auto& time = s.at("simulated_time");
  out << "simulated time  " << Fixed(s.at("simulated_s"), 0) << " s (travel "
      << Fixed(time.at("travel_s"), 0) << " s, turning " << Fixed(time.at("turn_s"), 0)
      << " s, pan/tilt " << Fixed(time.at("pan_tilt_s"), 0) << " s, detection "
      << Fixed(time.at("detection_s"), 0) << " s)\n";
  out << "views           " << s.at("views") << " (first object in view "
      << s.at("first_object_view") << "; every sought object by view "
      << (s.at("all_sought_found_view") == 0 ? std::string("-")
                                             : s.at("all_sought_found_view").dump())
      << ")\n";
  out << "travel          " << Fixed(s.at("travel_m"), 1) << " m\n";
  out << "server time     " << Fixed(s.at("server_s"), 1) << " s\n";
  out << "objects found   " << s.at("objects_found") << " / " << s.at("objects_present")
      << " present (" << s.at("sought_objects_found") << " / " << s.at("sought_objects_present")
      << " of the sought scenes' types)\n";
  out << "scenes complete ";
  const auto& complete = s.at("complete_categories");
  if (complete.empty()) out << "none";
  for (std::size_t i = 0; i < complete.size(); ++i)
    out << (i ? ", " : "") << complete[i].get<std::string>();
  out << "\n";
  for (const auto& b : s.at("best"))
    out << "  " << b.at("category").get<std::string>() << " " << Fixed(b.at("confidence"), 2)
        << " (" << b.at("missing") << " missing)\n";
  for (const auto& m : s.at("missing")) {
    out << "  missing from " << m.at("category").get<std::string>() << ": ";
    if (!m.at("recognized").get<bool>()) out << "none of its objects found";
    for (std::size_t i = 0; i < m.at("objects").size(); ++i)
      out << (i ? ", " : "") << m.at("objects")[i].get<std::string>();
    out << "\n";
  }
  if (!s.at("direct_search").is_null()) {
    const auto& d = s.at("direct_search");
    out << "direct search   " << d.at("places_seen") << " of " << d.at("places")
        << " reachable places seen (" << Fixed(100 * d.at("share_seen").get<double>(), 0) << " %), "
        << d.at("covered") << " of " << d.at("hypotheses") << " reachable hypotheses covered ("
        << d.value("unreachable", 0) << " no view can cover)\n";
  }
  out << "stopped         " << s.at("stop_reason").get<std::string>() << "\n";
  return out.str();
}

nlohmann::json TraceJson(const Episode& episode, const EpisodeResult& result,
                         const EpisodeInfo& info) {
  nlohmann::json views = nlohmann::json::array();
  for (const ViewRecord& v : episode.views()) {
    nlohmann::json detections = nlohmann::json::array();
    for (const DetectedObject& d : v.detections) {
      nlohmann::json object = PoseJson(d.T_world_object);
      object["type"] = d.type;
      object["id"] = d.id;
      detections.push_back(object);
    }
    nlohmann::json planned = nullptr;
    if (v.planned) {
      const v1::ViewRating& r = v.planned->rating;
      planned = {{"utility", r.utility()},
                 {"utility_normalized", r.utility_normalized()},
                 {"rating", r.rating()},
                 {"base_travel", r.base_travel()},
                 {"base_rotation", r.base_rotation()},
                 {"pan_tilt", r.pan_tilt()},
                 {"recognition", r.recognition()},
                 {"travel_distance", r.travel_distance()},
                 {"covered_poses", v.planned->covered_poses}};
    }
    views.push_back({{"index", v.index},
                     {"phase", v.phase},
                     {"from", StateJson(v.from)},
                     {"target", StateJson(v.target)},
                     {"robot", StateJson(v.robot)},
                     {"reachable", v.reachable},
                     {"travel_m", v.travel},
                     {"seconds", v.seconds},
                     {"time",
                      {{"travel_s", v.time.travel},
                       {"turn_s", v.time.turn},
                       {"pan_tilt_s", v.time.pan_tilt},
                       {"detection_s", v.time.detection}}},
                     {"camera_pose", PoseJson(v.T_world_camera)},
                     {"searched_types", v.types},
                     {"detections", detections},
                     {"new_objects", v.new_objects},
                     {"found_total", v.found_total},
                     {"best", {{"category", v.best_category}, {"confidence", v.best_confidence}}},
                     {"server", planned}});
  }
  nlohmann::json predictions = nlohmann::json::array();
  for (const v1::PredictedPose& p : result.predictions) {
    nlohmann::json pose = PoseJson(ToIsometry(p.pose()));
    pose["type"] = p.object().type();
    pose["id"] = p.object().id();
    pose["category"] = p.category();
    predictions.push_back(pose);
  }
  return {{"strategy", info.strategy},
          {"world", info.world},
          {"start", info.start},
          {"seed", info.seed},
          {"session_id", result.session_id},
          {"views", views},
          {"last_predictions", predictions}};
}

}  // namespace sightline::sim
