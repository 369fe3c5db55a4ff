#include "clients/sim/run.h"

#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "clients/channel_credentials.h"
#include "clients/sim/picture.h"
#include "clients/sim/report.h"
#include "clients/sim/strategy_asr.h"
#include "clients/sim/strategy_coverage.h"
#include "clients/sim/strategy_direct.h"
#include "clients/sim/visibility.h"

namespace sightline::sim {
namespace {

struct Arguments {
  std::string server;
  clients::ChannelSecurity security;
  std::string world;
  std::string env_dir;
  std::string strategy = "asr";
  std::uint64_t seed = 1;
  int start = 0;
  int max_views = 200;
  std::string picture, summary_json, trace_json;
  std::string environment = "lab";
  std::string completion = "any";
  double min_confidence = 0.85;
  double coverage_spacing = 1.0;
  std::vector<double> coverage_tilts = CoverageOptions{}.tilts_deg;
  PerceptionOptions perception;
  bool check_visibility = false;
  bool no_demonstrated_places = false;
};

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  file << text;
  if (!file) throw std::runtime_error(path + ": cannot write");
}

// The server needs the map to plan views; a robot brings its own.
void EnsureEnvironment(ServerClient& client, const std::string& name, const Environment& env,
                       std::ostream& out) {
  if (client.GetEnvironment(name)) return;
  v1::PutEnvironmentRequest put;
  put.mutable_environment()->set_name(name);
  *put.mutable_environment()->mutable_map() = env.map;
  const v1::Environment stored = client.PutEnvironment(put);
  out << "environment " << name << " put as version " << stored.version() << "\n";
}

int Run(const Arguments& args, std::ostream& out) {
  const World world = LoadWorld(args.world, args.env_dir);
  if (args.start < 0 || args.start >= static_cast<int>(world.env.start_poses.size()))
    throw std::runtime_error("--start " + std::to_string(args.start) + ": the environment has " +
                             std::to_string(world.env.start_poses.size()) + " start positions");
  for (const double tilt : args.coverage_tilts)
    if (tilt < world.env.robot.tilt_min_deg || tilt > world.env.robot.tilt_max_deg)
      throw std::runtime_error("--coverage-tilts " + std::to_string(tilt) +
                               ": outside the robot's tilt limits [" +
                               std::to_string(world.env.robot.tilt_min_deg) + ", " +
                               std::to_string(world.env.robot.tilt_max_deg) + "]");
  if (args.check_visibility) {
    const Perception perception(world.env, args.perception);
    const auto start = world.env.start_poses[static_cast<std::size_t>(args.start)];
    for (const ObjectVisibility& v : CheckVisibility(world, perception, start)) {
      out << v.object->type << " " << v.object->id << ": seen from " << v.views << " sampled views";
      if (v.example)
        out << ", e.g. base (" << v.example->x() << ", " << v.example->y() << ") heading "
            << v.example->yaw_deg() << " tilt " << v.example->tilt_deg();
      out << "\n";
    }
    return 0;
  }
  if (args.server.empty()) throw std::runtime_error("--server is required");
  ServerClient client(clients::OpenChannel(args.server, args.security));
  EnsureEnvironment(client, args.environment, world.env, out);
  SearchGoal goal = GoalFromModels(client.ListModels());
  goal.environment = args.environment;
  goal.seed = args.seed;
  goal.min_confidence = args.min_confidence;
  goal.completion = args.completion == "all" ? v1::ALL_CATEGORIES : v1::ANY_CATEGORY;
  goal.demonstrated_places = !args.no_demonstrated_places;

  PerceptionOptions perception = args.perception;
  perception.seed = args.seed;
  Episode episode(world, perception, MotionModel{},
                  world.env.start_poses[static_cast<std::size_t>(args.start)]);
  const int present = static_cast<int>(world.objects.size());
  episode.on_view = [&](const ViewRecord& record) {
    out << ProgressLine(record, present) << std::endl;
  };
  StrategyOptions options;
  options.max_views = args.max_views;
  options.coverage.spacing = args.coverage_spacing;
  options.coverage.tilts_deg = args.coverage_tilts;
  options.on_session = [&out](const std::string& id) {
    out << "session " << id << "  (web console: #/search/session/" << id << ")" << std::endl;
  };
  const EpisodeResult result =
      args.strategy == "coverage" ? RunCoverage(episode, client, goal, options)
      : args.strategy == "direct" ? RunDirect(episode, client, goal, options)
                                  : RunAsr(episode, client, goal, options);

  EpisodeInfo info{args.strategy,
                   std::filesystem::path(args.world).filename().string(),
                   args.start,
                   args.seed,
                   client.server_seconds(),
                   perception};
  const nlohmann::json summary = SummaryJson(episode, goal, result, info);
  out << SummaryText(summary);
  if (!args.summary_json.empty()) WriteFile(args.summary_json, summary.dump(2) + "\n");
  if (!args.trace_json.empty())
    WriteFile(args.trace_json, TraceJson(episode, result, info).dump(1) + "\n");
  if (!args.picture.empty()) {
    PictureOptions picture;
    picture.title = info.world + ", " + info.strategy + ": " +
                    std::to_string(episode.views().size()) + " views, " +
                    (result.complete ? "complete" : "not complete");
    picture.hypotheses = result.hypotheses;
    WriteFile(args.picture, RenderPicture(episode, result.predictions, picture));
    out << "picture         " << args.picture << "\n";
  }
  return 0;
}

}  // namespace

int RunSim(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"sightline-sim: a simulated robot searching scenes with a Sightline server"};
  Arguments args;
  app.add_option("--server", args.server,
                 "HOST:PORT of sightlined (required but for --check-visibility)");
  clients::AddChannelSecurityOptions(app, args.security);
  app.add_option("--world", args.world, "objects file (docs/sim.md)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--env", args.env_dir, "environment directory (default: <world dir>/../env)");
  app.add_option("--strategy", args.strategy, "asr, direct or coverage")
      ->check(CLI::IsMember({"asr", "direct", "coverage"}))
      ->capture_default_str();
  app.add_option("--seed", args.seed, "seeds the server's predictions and the perception noise")
      ->capture_default_str();
  app.add_option("--start", args.start, "start position group of robot_camera_params.json")
      ->capture_default_str();
  app.add_option("--max-views", args.max_views, "view budget")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--picture", args.picture, "write a top-down SVG of the episode");
  app.add_option("--summary-json", args.summary_json, "write the summary as JSON");
  app.add_option("--trace-json", args.trace_json, "write every view as JSON");
  app.add_option("--environment", args.environment, "the map's name on the server (put if missing)")
      ->capture_default_str();
  app.add_option("--completion", args.completion, "any or all sought scenes complete")
      ->check(CLI::IsMember({"any", "all"}))
      ->capture_default_str();
  app.add_option("--min-confidence", args.min_confidence, "a scene is complete at this confidence")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--coverage-spacing", args.coverage_spacing, "metres between coverage positions")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--coverage-tilts", args.coverage_tilts,
                 "tilts (degrees, positive looks up) taken at every coverage heading")
      ->delimiter(',')
      ->check(CLI::Range(-90.0, 90.0))
      ->capture_default_str();
  app.add_option("--noise-position", args.perception.sigma_position, "σ of detected positions (m)");
  app.add_option("--noise-angle", args.perception.sigma_angle,
                 "σ of detected orientations (rad, per axis)");
  app.add_option("--miss-probability", args.perception.miss_probability,
                 "chance to miss a visible object")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--no-demonstrated-places", args.no_demonstrated_places,
               "asr: search uninformed until the first object, and never ask the server to look "
               "where the scenes were demonstrated");
  app.add_flag("--occlusion", args.perception.occlusion, "furniture boxes block the line of sight");
  app.add_flag("--check-visibility", args.check_visibility,
               "print from how many sampled views each object can be seen at all, and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e, out, err);
  }
  try {
    return Run(args, out);
  } catch (const clients::ChannelSecurityError& e) {
    err << "sightline-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "sightline-sim: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace sightline::sim
