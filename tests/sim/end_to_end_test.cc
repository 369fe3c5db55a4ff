// sightline-sim against the real sightlined on the real lab (../shared/data):
// story_1's models, the lab map, and the world with the place setting moved
// on its table. The asr strategy must complete a scene, and every detection
// in the trace must obey the frustum rule.

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "clients/sim/perception.h"
#include "clients/sim/report.h"
#include "sightline/v1/search.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/real_data.h"

namespace sightline::integration {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class SimEndToEnd : public ServerTest {};

TEST_F(SimEndToEnd, AsrCompletesTheMovedPlaceSettingWithConsistentDetections) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  const auto world_file =
      data / "worlds" / "story_1_only_gedeck_rotated_and_displaced_on_same_tabel.json";
  const auto summary_file = dir() / "summary.json", trace_file = dir() / "trace.json";
  const auto picture_file = dir() / "picture.svg";
  const CliResult run =
      RunProgram({SIGHTLINE_SIM, "--server", server().address(), "--world", world_file.string(),
                  "--strategy", "asr", "--max-views", "60", "--summary-json", summary_file.string(),
                  "--trace-json", trace_file.string(), "--picture", picture_file.string()},
                 dir(), Seconds(540));
  ASSERT_EQ(run.code(), 0) << run.out << run.err;

  const nlohmann::json summary = ReadJson(summary_file);
  EXPECT_TRUE(summary.at("complete").get<bool>()) << run.out;
  EXPECT_FALSE(summary.at("complete_categories").empty()) << run.out;
  EXPECT_FALSE(summary.at("session_id").get<std::string>().empty());
  // The progress line of every view, then the summary.
  EXPECT_NE(run.out.find("view 1  found "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("scenes complete "), std::string::npos) << run.out;

  // Re-check every detection with the perception rule from the trace's
  // camera pose, and that nothing of a searched type in view was left out.
  const sim::World world = sim::LoadWorld(world_file);
  const sim::Perception perception(world.env);
  const nlohmann::json trace = ReadJson(trace_file);
  ASSERT_EQ(trace.at("views").size(), summary.at("views").get<std::size_t>());
  int asr_views = 0, detections = 0;
  for (const nlohmann::json& view : trace.at("views")) {
    asr_views += view.at("phase") == "asr" ? 1 : 0;
    const Eigen::Isometry3d camera = sim::PoseFromJson(view.at("camera_pose"));
    const auto types = view.at("searched_types").get<std::vector<std::string>>();
    std::set<std::string> detected;
    for (const nlohmann::json& d : view.at("detections")) {
      detected.insert(d.at("type").get<std::string>() + "#" + d.at("id").get<std::string>());
      ++detections;
    }
    for (const sim::WorldObject& object : world.objects) {
      const bool searched = std::find(types.begin(), types.end(), object.type) != types.end();
      const bool expected =
          view.at("reachable").get<bool>() && searched && perception.Visible(camera, object);
      EXPECT_EQ(detected.count(object.type + "#" + object.id), expected ? 1u : 0u)
          << "view " << view.at("index") << ": " << object.type << " " << object.id;
    }
  }
  EXPECT_GT(asr_views, 0) << "the server's session never guided the robot";
  EXPECT_GT(detections, 0);
  EXPECT_NE(ReadFileText(picture_file).find("(found)</title>"), std::string::npos);
}

// The baseline on the same world: the uninformed search covers the map at
// one tilt and needs far more views than asr, which is the point of asr.
TEST_F(SimEndToEnd, CoverageNeedsMoreViewsThanAsr) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  const auto world_file =
      data / "worlds" / "story_1_only_gedeck_rotated_and_displaced_on_same_tabel.json";
  auto run = [&](const std::string& strategy) {
    const auto summary_file = dir() / (strategy + ".json");
    const CliResult result =
        RunProgram({SIGHTLINE_SIM, "--server", server().address(), "--world", world_file.string(),
                    "--strategy", strategy, "--summary-json", summary_file.string()},
                   dir(), Seconds(540));
    EXPECT_EQ(result.code(), 0) << result.out << result.err;
    return result.code() == 0 ? ReadJson(summary_file) : nlohmann::json::object();
  };
  const nlohmann::json asr = run("asr"), coverage = run("coverage");
  ASSERT_TRUE(asr.contains("views") && coverage.contains("views"));
  EXPECT_TRUE(asr.at("complete").get<bool>());
  EXPECT_LE(asr.at("views").get<int>() * 5, coverage.at("views").get<int>() * 3);  // ≤ 60 %
  EXPECT_LT(asr.at("travel_m").get<double>(), coverage.at("travel_m").get<double>());
  EXPECT_TRUE(coverage.at("session_id").get<std::string>().empty());
  EXPECT_GT(coverage.at("objects_found").get<int>(), 0);
}

}  // namespace
}  // namespace sightline::integration
