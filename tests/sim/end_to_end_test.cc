// sightline-sim against the real sightlined: on the project's own example
// world (examples/worlds, examples/env; runs everywhere), and on the real lab
// (../shared/data: story_1's models, the lab map, and the world with the
// place setting moved on its table). The asr strategy must complete the
// scenes, and every detection in the trace must obey the perception rule.

#include <algorithm>
#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "clients/sim/perception.h"
#include "clients/sim/report.h"
#include "sightline/v1/search.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/build_paths.h"
#include "tests/support/real_data.h"
#include "tests/support/sanitizers.h"

namespace sightline::integration {
namespace {

using testing::SimProgram;

// The episodes too long for the sanitizers; scripts/test runs them in its
// optimized pass.
constexpr const char* kInOptimizedPass = "sanitizer pass: this episode runs in the optimized pass";

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

struct TraceCounts {
  int asr_views = 0;  // views the server's session planned
  int detections = 0;
};

// Re-checks every detection of the trace with the perception rule from the
// trace's camera pose, and that nothing of a searched type in view was left
// out.
TraceCounts ExpectTraceObeysPerception(const std::filesystem::path& world_file,
                                       const nlohmann::json& summary,
                                       const std::filesystem::path& trace_file) {
  const sim::World world = sim::LoadWorld(world_file);
  const sim::Perception perception(world.env);
  const nlohmann::json trace = ReadJson(trace_file);
  EXPECT_EQ(trace.at("views").size(), summary.at("views").get<std::size_t>());
  TraceCounts counts;
  for (const nlohmann::json& view : trace.at("views")) {
    counts.asr_views += view.at("phase") == "asr" || view.at("phase") == "demonstrated" ? 1 : 0;
    const Eigen::Isometry3d camera = sim::PoseFromJson(view.at("camera_pose"));
    const auto types = view.at("searched_types").get<std::vector<std::string>>();
    std::set<std::string> detected;
    for (const nlohmann::json& d : view.at("detections")) {
      detected.insert(d.at("type").get<std::string>() + "#" + d.at("id").get<std::string>());
      ++counts.detections;
    }
    for (const sim::WorldObject& object : world.objects) {
      const bool searched = std::find(types.begin(), types.end(), object.type) != types.end();
      const bool expected =
          view.at("reachable").get<bool>() && searched && perception.Visible(camera, object);
      EXPECT_EQ(detected.count(object.type + "#" + object.id), expected ? 1u : 0u)
          << "view " << view.at("index") << ": " << object.type << " " << object.id;
    }
  }
  return counts;
}

const std::filesystem::path kExampleWorld = kExamplesDir / "worlds" / "breakfast_kitchen.json";

class SimEndToEnd : public ServerTest {
 protected:
  // The server on the example object database, with both example categories
  // learned as stars (quick). The sim puts the kitchen map itself.
  void PrepareExampleKitchen() {
    StopServer();
    StartServer({"--object-db", (kExamplesDir / "env" / "object_database.json").string()});
    UploadExamples();
    for (const char* category : {"breakfast_setting", "coffee_corner"}) {
      const v1::Job job = LearnAndWait(category, v1::TOPOLOGY_STRATEGY_STAR);
      ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
    }
  }

  // One episode on the example world; its summary (empty if it failed).
  nlohmann::json RunKitchenEpisode(const std::string& strategy,
                                   std::vector<std::string> extra_args = {}) {
    const auto summary_file = dir() / (strategy + "_summary.json");
    std::vector<std::string> args = {
        SimProgram(),    "--server",       server().address(),   "--world", kExampleWorld.string(),
        "--environment", "kitchen",        "--completion",       "all",     "--strategy",
        strategy,        "--summary-json", summary_file.string()};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    last_run_ = RunProgram(args, dir(), Seconds(540));
    EXPECT_EQ(last_run_.code(), 0) << last_run_.out << last_run_.err;
    return last_run_.code() == 0 ? ReadJson(summary_file) : nlohmann::json::object();
  }

  CliResult last_run_;
};

TEST_F(SimEndToEnd, AsrFindsBothExampleScenesInTheKitchenWithConsistentDetections) {
  PrepareExampleKitchen();
  ASSERT_FALSE(HasFatalFailure());
  const auto trace_file = dir() / "trace.json";
  const nlohmann::json summary = RunKitchenEpisode("asr", {"--trace-json", trace_file.string()});
  ASSERT_TRUE(summary.contains("views")) << last_run_.out;
  EXPECT_TRUE(summary.at("complete").get<bool>()) << last_run_.out;
  EXPECT_EQ(summary.at("complete_categories"),
            nlohmann::json::array({"breakfast_setting", "coffee_corner"}))
      << last_run_.out;
  EXPECT_LT(summary.at("views").get<int>(), 40) << last_run_.out;
  EXPECT_EQ(summary.at("objects_found").get<int>(), 10) << last_run_.out;
  const TraceCounts counts = ExpectTraceObeysPerception(kExampleWorld, summary, trace_file);
  EXPECT_GT(counts.asr_views, 0) << "the server's session never guided the robot";
  EXPECT_GT(counts.detections, 0);
}

// What is compared: the views each strategy spends until it stops, not
// views to the same result. asr stops with both scenes complete; coverage
// would stop as soon as its own recognition of what it found were complete,
// but its fixed tilt (-35°) never fits the coffee machine into the frustum,
// so today it stops at the view budget (200) with one object missing.
TEST_F(SimEndToEnd, CoverageNeedsMoreViewsThanAsrOnTheExampleWorld) {
  PrepareExampleKitchen();
  ASSERT_FALSE(HasFatalFailure());
  const nlohmann::json asr = RunKitchenEpisode("asr"), coverage = RunKitchenEpisode("coverage");
  ASSERT_TRUE(asr.contains("views") && coverage.contains("views"));
  EXPECT_TRUE(asr.at("complete").get<bool>());
  EXPECT_LT(asr.at("views").get<int>(), coverage.at("views").get<int>());
  EXPECT_TRUE(coverage.at("session_id").get<std::string>().empty());
  EXPECT_GT(coverage.at("objects_found").get<int>(), 0);
}

// The uninformed baseline completes the example: it looks wherever the
// furniture could hold an object until both scenes are complete.
TEST_F(SimEndToEnd, DirectCompletesTheExampleWorld) {
  PrepareExampleKitchen();
  ASSERT_FALSE(HasFatalFailure());
  const auto picture_file = dir() / "direct.svg";
  const nlohmann::json summary =
      RunKitchenEpisode("direct", {"--max-views", "400", "--picture", picture_file.string()});
  ASSERT_TRUE(summary.contains("views")) << last_run_.out;
  EXPECT_TRUE(summary.at("complete").get<bool>()) << last_run_.out;
  EXPECT_EQ(summary.at("objects_found").get<int>(), 10) << last_run_.out;
  EXPECT_TRUE(summary.at("session_id").get<std::string>().empty());
  const nlohmann::json& direct = summary.at("direct_search");
  ASSERT_FALSE(direct.is_null()) << last_run_.out;
  EXPECT_GT(direct.at("covered").get<int>(), 0);
  EXPECT_LT(direct.at("covered").get<int>(), direct.at("hypotheses").get<int>())
      << "it should stop when complete, not when everything is covered";
  EXPECT_GT(summary.at("simulated_s").get<double>(), 0);
  EXPECT_NE(ReadFileText(picture_file).find("direct-search place"), std::string::npos);
}

// A world where the coffee corner cannot be completed (its machine is
// absent): asr stops by itself once the direct search has seen every
// reachable place, well within its budget, and says what is missing.
TEST_F(SimEndToEnd, AsrStopsByItselfAndReportsWhatIsMissingWhenASceneCannotComplete) {
  // Every reachable place of the kitchen: 37 s under the sanitizers, 4 s optimized.
  if (testing::kUnderAsan) GTEST_SKIP() << kInOptimizedPass;
  PrepareExampleKitchen();
  ASSERT_FALSE(HasFatalFailure());
  nlohmann::json world = ReadJson(kExampleWorld);
  nlohmann::json kept = nlohmann::json::array();
  for (const nlohmann::json& object : world.at("objects"))
    if (object.at("type") != "CoffeeMachine") kept.push_back(object);
  ASSERT_EQ(kept.size() + 1, world.at("objects").size());
  world["objects"] = kept;
  const auto world_file = dir() / "no_machine.json";
  {
    std::ofstream out(world_file);
    out << world.dump();
  }
  const auto summary_file = dir() / "summary.json";
  const CliResult run = RunProgram(
      {SimProgram(), "--server", server().address(), "--world", world_file.string(), "--env",
       (kExamplesDir / "env").string(), "--environment", "kitchen", "--completion", "all",
       "--strategy", "asr", "--max-views", "400", "--summary-json", summary_file.string()},
      dir(), Seconds(540));
  ASSERT_EQ(run.code(), 0) << run.out << run.err;
  const nlohmann::json summary = ReadJson(summary_file);
  EXPECT_FALSE(summary.at("complete").get<bool>());
  EXPECT_EQ(summary.at("complete_categories"), nlohmann::json::array({"breakfast_setting"}));
  EXPECT_EQ(summary.at("stop_reason").get<std::string>().rfind("every reachable place seen", 0), 0u)
      << run.out;
  EXPECT_LT(summary.at("views").get<int>(), 400) << "stopped at the budget, not by itself";
  bool machine_missing = false;
  for (const nlohmann::json& m : summary.at("missing"))
    if (m.at("category") == "coffee_corner")
      for (const nlohmann::json& o : m.at("objects"))
        machine_missing |= o.get<std::string>().rfind("CoffeeMachine", 0) == 0;
  EXPECT_TRUE(machine_missing) << run.out;
  EXPECT_NE(run.out.find("missing from coffee_corner: CoffeeMachine"), std::string::npos)
      << run.out;
  const nlohmann::json& direct = summary.at("direct_search");
  ASSERT_FALSE(direct.is_null()) << run.out;
  EXPECT_GE(direct.at("share_seen").get<double>(), 0.9) << run.out;
}

TEST_F(SimEndToEnd, AsrCompletesTheMovedPlaceSettingWithConsistentDetections) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  const auto world_file =
      data / "worlds" / "story_1_only_gedeck_rotated_and_displaced_on_same_tabel.json";
  const auto summary_file = dir() / "summary.json", trace_file = dir() / "trace.json";
  const auto picture_file = dir() / "picture.svg";
  const CliResult run =
      RunProgram({SimProgram(), "--server", server().address(), "--world", world_file.string(),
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

  const TraceCounts counts = ExpectTraceObeysPerception(world_file, summary, trace_file);
  EXPECT_GT(counts.asr_views, 0) << "the server's session never guided the robot";
  EXPECT_GT(counts.detections, 0);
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
        RunProgram({SimProgram(), "--server", server().address(), "--world", world_file.string(),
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

// Issue 19's first target on the world where the direct search used to
// fall short: from start 1 it covered every place it could without framing
// the cupboard's low deep plate, which --check-visibility sees from tilt
// -45° only. Now its views hold the largest sought object around a place,
// and the next-best-view looks at the tilt limits at every 5° of heading.
TEST_F(SimEndToEnd, DirectSeesTheCupboardsLowPlateAndCompletes) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  // About a thousand views (230 s optimized): under the sanitizers it would
  // outlast its timeout.
  if (testing::kUnderAsan) GTEST_SKIP() << kInOptimizedPass;
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  const auto world_file = data / "worlds" / "story_1_all_in_schrank.json";
  const auto summary_file = dir() / "direct.json", trace_file = dir() / "trace.json";
  const CliResult run =
      RunProgram({SimProgram(), "--server", server().address(), "--world", world_file.string(),
                  "--strategy", "direct", "--start", "1", "--max-views", "1500", "--summary-json",
                  summary_file.string(), "--trace-json", trace_file.string()},
                 dir(), Seconds(840));
  ASSERT_EQ(run.code(), 0) << run.out << run.err;
  const nlohmann::json summary = ReadJson(summary_file);
  EXPECT_TRUE(summary.at("complete").get<bool>()) << run.out;
  EXPECT_EQ(summary.at("sought_objects_found"), summary.at("sought_objects_present")) << run.out;
  EXPECT_GT(summary.at("direct_search").at("unreachable").get<int>(), 0) << run.out;
  ExpectTraceObeysPerception(world_file, summary, trace_file);
}

// Calls of `method` the server answered OK so far.
int AnsweredCalls(const ServerProcess& server, const std::string& method) {
  int calls = 0;
  for (const std::string& line : server.LogLines("rpc")) {
    const nlohmann::json record = nlohmann::json::parse(line);
    calls += record.value("method", "") == method && record.value("code", "") == "OK" ? 1 : 0;
  }
  return calls;
}

// The issue's acceptance: the server restarts in the middle of an episode,
// and the episode continues with the same session, which is in the store.
// The same episode first runs undisturbed, for reference.
TEST_F(SimEndToEnd, AnEpisodeContinuesItsSessionAcrossAServerRestart) {
  SIGHTLINE_REQUIRE_REAL_DATA(data);
  PrepareStory1Lab(data);
  ASSERT_FALSE(HasFatalFailure());
  // SIGTERM with a grace longer than any call (the sim's 300 s deadline)
  // lets the call in flight finish and refuses the next one, so every call
  // takes effect exactly once and the episode must equal the reference.
  // (After a SIGKILL between a call's store write and its answer the robot
  // repeats the call; a repeated NextView draws new predictions, seed +
  // views asked, and the episode rightly takes another course.)
  const std::vector<std::string> server_args = {
      "--object-db", (data / "env" / "object_database.json").string(), "--shutdown-grace", "300"};
  StopServer();
  StartServer(server_args);
  ASSERT_FALSE(HasFatalFailure());
  const auto world_file =
      data / "worlds" / "story_1_only_gedeck_rotated_and_displaced_on_same_tabel.json";
  auto sim = [&](const std::string& name) {
    // From start 1 the session guides about ten views: time to restart the
    // server within it.
    return RunProgram(
        {SimProgram(), "--server", server().address(), "--world", world_file.string(), "--strategy",
         "asr", "--start", "1", "--summary-json", (dir() / (name + "-summary.json")).string(),
         "--trace-json", (dir() / (name + "-trace.json")).string()},
        dir(), Seconds(1500));
  };
  const CliResult reference = sim("reference");
  ASSERT_EQ(reference.code(), 0) << reference.out << reference.err;
  const nlohmann::json reference_summary = ReadJson(dir() / "reference-summary.json");
  const nlohmann::json reference_trace = ReadJson(dir() / "reference-trace.json");
  ASSERT_TRUE(reference_summary.at("complete").get<bool>()) << reference.out;
  const int reference_reports = AnsweredCalls(server(), "ReportDetections");
  ASSERT_GE(reference_reports, 4) << "too short a session to restart the server in:\n"
                                  << reference.out;

  CliResult restarted;
  std::atomic<bool> ended = false;
  std::thread episode([&] {
    restarted = sim("restarted");
    ended = true;
  });
  // A third into the session (in asr, reports only follow StartSearch).
  PollUntil(
      [&] {
        return ended || AnsweredCalls(server(), "ReportDetections") >=
                            reference_reports + reference_reports / 3;
      },
      Seconds(1500), std::chrono::milliseconds(50));
  const bool midway = !ended;
  const auto started = server().LogLines("search.started");
  if (midway) {
    const int port = server().port();
    StopServer();
    StartServer(server_args, port);
  }
  episode.join();
  ASSERT_TRUE(midway) << "the episode ended before the restart; " << restarted.out << restarted.err;
  ASSERT_EQ(started.size(), 2u);
  const std::string session = nlohmann::json::parse(started[1]).at("session").get<std::string>();
  ASSERT_NE(session, reference_summary.at("session_id").get<std::string>());

  ASSERT_EQ(restarted.code(), 0) << restarted.out << restarted.err;
  const nlohmann::json summary = ReadJson(dir() / "restarted-summary.json");
  const nlohmann::json trace = ReadJson(dir() / "restarted-trace.json");
  EXPECT_EQ(summary.at("session_id").get<std::string>(), session);
  EXPECT_TRUE(summary.at("complete").get<bool>()) << restarted.out;
  // The restarted server carried on the session and started none.
  EXPECT_GT(AnsweredCalls(server(), "ReportDetections"), 0) << server().LogText();
  EXPECT_TRUE(server().LogLines("search.started").empty()) << server().LogText();
  // Everything but the session id and the wall time is the reference's.
  for (const char* field : {"views", "first_object_view", "travel_m", "simulated_s",
                            "objects_found", "complete_categories", "best", "stop_reason"})
    EXPECT_EQ(summary.at(field), reference_summary.at(field)) << field;
  ASSERT_EQ(trace.at("views").size(), reference_trace.at("views").size());
  for (std::size_t i = 0; i < trace.at("views").size(); ++i)
    EXPECT_EQ(trace.at("views")[i], reference_trace.at("views")[i]) << "view " << i + 1;
  EXPECT_EQ(trace.at("last_predictions"), reference_trace.at("last_predictions"));
}

}  // namespace
}  // namespace sightline::integration
