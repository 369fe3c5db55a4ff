// A whole search session on the real lab (../shared/data): the story_1
// world, its demonstrations and the lab map. The test plays the robot: it
// takes the views the server proposes and detects, with the simulated
// perception rule of search.md §6, the world's objects in them.

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "sightline/v1/search.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/real_data.h"

namespace sightline::integration {
namespace {

constexpr double kPi = 3.14159265358979323846;

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

Eigen::Isometry3d PoseOf(const nlohmann::json& object) {
  const auto& p = object.at("position");
  const auto& q = object.at("orientation");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  pose.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  return pose;
}

// The simulated perception of search.md §6 with the default camera.
class Perception {
 public:
  explicit Perception(const std::filesystem::path& data) {
    // Named: a range-for over a temporary's member would outlive it.
    const nlohmann::json boxes = ReadJson(data / "env" / "object_bounding_boxes.json");
    for (const auto& [type, corners] : boxes.at("corners").items()) {
      for (const auto& c : corners) corners_[type].emplace_back(c[0], c[1], c[2]);
    }
    const nlohmann::json database = ReadJson(data / "env" / "object_database.json");
    for (const auto& [key, entry] : database.at("objects").items()) {
      const std::string type = entry.at("type");
      if (!entry.contains("normals")) continue;
      const std::string file = type + ".nv.txt";  // the type's own set
      if (!entry.at("normals").contains(file)) continue;
      for (const auto& n : entry.at("normals").at(file))
        normals_[type].push_back(Eigen::Vector3d(n[0], n[1], n[2]).normalized());
    }
  }

  // Every corner of the object's box in the frustum of one lens, and a
  // normal facing that lens within 63.4° (rating > 0.2).
  bool Detects(const Eigen::Isometry3d& camera, const std::string& type,
               const Eigen::Isometry3d& object) const {
    for (const Eigen::Vector3d& lens :
         {Eigen::Vector3d(0, -0.067, 0.04), Eigen::Vector3d(0, 0.086, 0.04)}) {
      const Eigen::Isometry3d T_lens_object =
          (camera * Eigen::Translation3d(lens)).inverse(Eigen::Isometry) * object;
      std::vector<Eigen::Vector3d> corners = {Eigen::Vector3d::Zero()};
      if (auto it = corners_.find(type); it != corners_.end()) corners = it->second;
      const bool inside =
          std::all_of(corners.begin(), corners.end(), [&](const Eigen::Vector3d& c) {
            const Eigen::Vector3d l = T_lens_object * c;
            return l.x() >= 0.4 && l.x() <= 1.5 &&
                   std::abs(l.y()) <= l.x() * std::tan(15 * kPi / 180) &&
                   std::abs(l.z()) <= l.x() * std::tan(10 * kPi / 180);
          });
      if (!inside) continue;
      const auto normals = normals_.find(type);
      if (normals == normals_.end()) return true;
      const Eigen::Vector3d to_lens = -T_lens_object.translation().normalized();
      for (const Eigen::Vector3d& n : normals->second) {
        const double angle =
            std::acos(std::clamp((T_lens_object.linear() * n).dot(to_lens), -1.0, 1.0));
        if (angle < kPi / 2 && 0.5 + 0.5 * std::cos(2 * angle) > 0.2) return true;
      }
    }
    return false;
  }

 private:
  std::map<std::string, std::vector<Eigen::Vector3d>> corners_;
  std::map<std::string, std::vector<Eigen::Vector3d>> normals_;
};

v1::ObjectObservation Observation(const nlohmann::json& object) {
  v1::ObjectObservation o;
  o.set_type(object.at("type"));
  o.set_id(object.at("id"));
  const auto& p = object.at("position");
  const auto& q = object.at("orientation");
  auto* pose = o.mutable_pose();
  pose->mutable_position()->set_x(p[0]);
  pose->mutable_position()->set_y(p[1]);
  pose->mutable_position()->set_z(p[2]);
  pose->mutable_orientation()->set_w(q[0]);
  pose->mutable_orientation()->set_x(q[1]);
  pose->mutable_orientation()->set_y(q[2]);
  pose->mutable_orientation()->set_z(q[3]);
  return o;
}

struct Episode {
  bool complete = false;
  int views = 0;
  std::set<std::string> found;  // "type#id"
  std::string reason;           // why the server proposed no more views
};

class RealDataSearch : public ServerTest {
 protected:
  // search.md §5.3 with story 1's rule (any sought scene complete at 0.85),
  // from the original's first start pose with the world's first object
  // found; the robot is where each view puts it.
  Episode Run(const std::filesystem::path& data, const std::string& world_file) {
    Episode episode;
    const nlohmann::json world = ReadJson(data / "worlds" / world_file).at("objects");
    const Perception perception(data);
    auto search = v1::SearchService::NewStub(channel());
    v1::StartSearchRequest start;
    for (const std::string& category : kStory1Categories) start.add_categories(category);
    start.set_environment("lab");
    start.set_completion(v1::ANY_CATEGORY);
    // The prediction phase alone: without the direct search (on by default,
    // tests/sim's episodes run it), a session stops once no prediction is
    // worth a view.
    start.set_direct_search(v1::DIRECT_SEARCH_OFF);
    start.mutable_robot()->set_x(-1.1);
    start.mutable_robot()->set_y(-0.34);
    start.mutable_robot()->set_yaw_deg(110);
    // The robot's pan/tilt pivot sits 5.5 cm left of its base centre.
    start.mutable_robot_model()->mutable_base_to_pan_tilt()->set_y(0.055);
    start.mutable_robot_model()->mutable_base_to_pan_tilt()->set_z(1.486);
    *start.add_objects() = Observation(world[0]);
    episode.found.insert(start.objects(0).type() + "#" + start.objects(0).id());
    v1::SearchSession session;
    {
      grpc::ClientContext context;
      SetDeadline(context);
      const grpc::Status started = search->StartSearch(&context, start, &session);
      EXPECT_TRUE(started.ok()) << StatusText(started);
      if (!started.ok()) return episode;
    }
    for (; episode.views < 30 && !episode.complete; ++episode.views) {
      v1::NextBestViewResponse next;
      {
        grpc::ClientContext context;
        SetDeadline(context);
        v1::NextViewRequest request;
        request.set_session_id(session.id());
        const grpc::Status planned = search->NextView(&context, request, &next);
        EXPECT_TRUE(planned.ok()) << StatusText(planned);
        if (!planned.ok()) return episode;
      }
      if (!next.found()) {
        episode.reason = next.reason();
        break;
      }
      const auto& q = next.view().camera_pose().orientation();
      const auto& c = next.view().camera_pose().position();
      Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
      camera.translation() = Eigen::Vector3d(c.x(), c.y(), c.z());
      camera.linear() =
          Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
      v1::ReportDetectionsRequest report;
      report.set_session_id(session.id());
      *report.mutable_view() = next.view();
      const auto& types = next.view().object_types();
      for (const auto& object : world) {
        const std::string type = object.at("type");
        if (std::find(types.begin(), types.end(), type) == types.end()) continue;
        if (!perception.Detects(camera, type, PoseOf(object))) continue;
        *report.add_objects() = Observation(object);
        episode.found.insert(type + "#" + std::string(object.at("id")));
      }
      v1::ReportDetectionsResponse reported;
      grpc::ClientContext context;
      SetDeadline(context);
      const grpc::Status status = search->ReportDetections(&context, report, &reported);
      EXPECT_TRUE(status.ok()) << StatusText(status);
      if (!status.ok()) return episode;
      episode.complete = reported.complete();
      // Detections of one object from several views are fused into one.
      EXPECT_EQ(reported.session().found_objects_size(), static_cast<int>(episode.found.size()));
    }
    RecordProperty("views", episode.views);
    RecordProperty("objects_found", static_cast<int>(episode.found.size()));
    return episode;
  }
};

// The place setting moved and turned on its table, the cup already found:
// the session finds the rest and completes it.
TEST_F(RealDataSearch, Story1SessionCompletesTheMovedPlaceSetting) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  const Episode episode = Run(data, "story_1_only_gedeck_rotated_and_displaced_on_same_tabel.json");
  EXPECT_TRUE(episode.complete) << episode.views << " views, " << episode.found.size()
                                << " objects found; " << episode.reason;
  EXPECT_EQ(episode.found.size(), 8u);
}

// In story_1.json itself one object of the place setting (marker_6) lies in
// the dishwasher basket, so no sought scene can complete: the session finds
// what is on the table and then says that no view is worth it.
TEST_F(RealDataSearch, Story1SessionFindsTheTableAndThenStops) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  const Episode episode = Run(data, "story_1.json");
  EXPECT_FALSE(episode.complete);
  for (const char* object : {"Cup#011021054100", "PlateDeep#018054024100", "marker_1#052052051100",
                             "marker_2#052052051100", "marker_3#052052051100",
                             "marker_4#052052051100", "marker_5#052052051100"})
    EXPECT_EQ(episode.found.count(object), 1u) << object;
  EXPECT_LT(episode.views, 30);
  EXPECT_TRUE(episode.reason.starts_with("no view is worth it")) << episode.reason;
}

}  // namespace
}  // namespace sightline::integration
