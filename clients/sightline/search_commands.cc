// `put-env`, `envs`, `delete-env`, `predict`, `nbv`.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clients/sightline/commands.h"
#include "clients/sightline/print.h"
#include "clients/sightline/recognize_input.h"
#include "clients/sightline/validators.h"
#include "formats/demonstration_file.h"
#include "formats/occupancy_map_file.h"
#include "formats/predicted_poses_file.h"
#include "sightline/v1/recognition.grpc.pb.h"
#include "sightline/v1/search.grpc.pb.h"

namespace sightline::cli {
namespace {

struct SearchOptions {
  std::string file;
  std::string name;  // the environment's
  std::int64_t version = 0;
  std::vector<std::string> categories;
  int budget = 0;
  std::uint64_t seed = 0;
  double min_confidence = 0;
  std::string out;
  std::vector<double> robot;  // x, y, yaw in degrees
  double pan = 0;
  double tilt = 0;
  std::string object_db;
};

void PutEnvironment(Session& session, const SearchOptions& options) {
  v1::PutEnvironmentRequest request;
  try {
    *request.mutable_environment()->mutable_map() =
        formats::ParseOccupancyMapJson(ReadInputFile(options.file));
  } catch (const formats::FormatError& e) {
    throw InputError(options.file + ": " + e.what());
  }
  request.mutable_environment()->set_name(
      options.name.empty() ? std::filesystem::path(options.file).stem().string() : options.name);
  auto stub = v1::EnvironmentService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::Environment environment;
  if (const auto status = stub->PutEnvironment(&context, request, &environment); !status.ok())
    throw RpcError(status);
  std::cout << (session.options.json ? ToJson(environment) : FormatEnvironmentLine(environment));
}

void ListEnvironments(Session& session, const SearchOptions&) {
  auto stub = v1::EnvironmentService::NewStub(session.Channel());
  v1::ListEnvironmentsResponse all;
  v1::ListEnvironmentsRequest request;
  request.set_page_size(1000);
  do {
    grpc::ClientContext context;
    session.SetDeadline(context);
    v1::ListEnvironmentsResponse page;
    if (const auto status = stub->ListEnvironments(&context, request, &page); !status.ok())
      throw RpcError(status);
    for (auto& e : *page.mutable_environments()) *all.add_environments() = std::move(e);
    request.set_page_token(page.next_page_token());
  } while (!request.page_token().empty());
  std::cout << (session.options.json ? ToJson(all)
                                     : FormatEnvironmentTable(
                                           {all.environments().begin(), all.environments().end()}));
}

void DeleteEnvironment(Session& session, const SearchOptions& options) {
  auto stub = v1::EnvironmentService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::DeleteEnvironmentRequest request;
  request.set_name(options.name);
  request.set_version(options.version);
  v1::DeleteEnvironmentResponse response;
  if (const auto status = stub->DeleteEnvironment(&context, request, &response); !status.ok())
    throw RpcError(status);
  if (session.options.json) {
    std::cout << ToJson(response);
  } else {
    std::cout << "deleted " << options.name
              << (options.version == 0 ? "" : " version " + std::to_string(options.version))
              << "\n";
  }
}

v1::PredictPosesResponse Predict(Session& session, const SearchOptions& options) {
  v1::PredictPosesRequest request;
  for (auto& object : ParseRecognizeInput(options.file, ReadInputFile(options.file)))
    *request.add_objects() = std::move(object);
  for (const auto& category : options.categories) request.add_categories(category);
  request.set_pose_budget(options.budget);
  request.set_seed(options.seed);
  request.set_min_confidence(options.min_confidence);
  auto stub = v1::RecognitionService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::PredictPosesResponse response;
  if (const auto status = stub->PredictPoses(&context, request, &response); !status.ok())
    throw RpcError(status);
  return response;
}

void WriteOutput(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out.flush()) throw InputError("cannot write " + path);
}

void PredictCommand(Session& session, const SearchOptions& options) {
  const v1::PredictPosesResponse response = Predict(session, options);
  if (!options.out.empty()) WriteOutput(options.out, formats::PredictedPosesJson(response.poses()));
  std::cout << (session.options.json ? ToJson(response) : FormatPredictPosesResponse(response));
}

// The poses of a predicted-poses file, or those predicted from the objects
// of a query or demonstration file.
google::protobuf::RepeatedPtrField<v1::PredictedPose> PosesFor(Session& session,
                                                               const SearchOptions& options) {
  const std::string text = ReadInputFile(options.file);
  const auto document = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (document.is_object() && document.contains("poses")) {
    try {
      const auto poses = formats::ParsePredictedPosesJson(text);
      return {poses.begin(), poses.end()};
    } catch (const formats::FormatError& e) {
      throw InputError(options.file + ": " + e.what());
    }
  }
  return Predict(session, options).poses();
}

void NextBestViewCommand(Session& session, const SearchOptions& options) {
  v1::NextBestViewRequest request;
  *request.mutable_poses() = PosesFor(session, options);
  request.set_environment(options.name);
  request.set_environment_version(options.version);
  request.mutable_robot()->set_x(options.robot[0]);
  request.mutable_robot()->set_y(options.robot[1]);
  request.mutable_robot()->set_yaw_deg(options.robot[2]);
  request.mutable_robot()->set_pan_deg(options.pan);
  request.mutable_robot()->set_tilt_deg(options.tilt);
  if (!options.object_db.empty()) {
    try {
      for (auto& type : formats::ParseObjectDatabaseJson(ReadInputFile(options.object_db)))
        *request.add_object_types() = std::move(type);
    } catch (const formats::FormatError& e) {
      throw InputError(options.object_db + ": " + e.what());
    }
  }
  auto stub = v1::RecognitionService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::NextBestViewResponse response;
  if (const auto status = stub->NextBestView(&context, request, &response); !status.ok())
    throw RpcError(status);
  std::cout << (session.options.json ? ToJson(response) : FormatNextBestViewResponse(response));
}

CLI::App* AddCommand(CLI::App& app, Session& session, const std::string& name,
                     const std::string& description, std::shared_ptr<SearchOptions> options,
                     void (*run)(Session&, const SearchOptions&)) {
  auto* command = app.add_subcommand(name, description);
  command->callback([&session, name, options, run] {
    session.command = name;
    session.action = [&session, options, run] { run(session, *options); };
  });
  return command;
}

void AddPredictionOptions(CLI::App& command, SearchOptions& options) {
  command.add_option("--category", options.categories,
                     "only these categories (repeatable; default: every model)");
  command.add_option("--budget", options.budget, "predicted poses in all (default 1000)")
      ->check(CLI::Range(1, 100000));
  command.add_option("--seed", options.seed, "random seed (default 1)");
  command
      .add_option("--min-confidence", options.min_confidence,
                  "instances below this confidence do not predict, 0..1")
      ->check(CLI::Range(0.0, 1.0));
}

}  // namespace

void AddSearchCommands(CLI::App& app, Session& session) {
  auto options = std::make_shared<SearchOptions>();

  auto* put = AddCommand(app, session, "put-env",
                         "Upload an occupancy map (ROS map_server style JSON) as the next "
                         "version of an environment",
                         options, PutEnvironment);
  put->add_option("FILE", options->file, "map JSON file")->required();
  put->add_option("--name", options->name, "environment name (default: the file name's stem)");

  AddCommand(app, session, "envs", "List the newest version of every environment", options,
             ListEnvironments);

  auto* remove = AddCommand(app, session, "delete-env",
                            "Delete one version or every version of an environment", options,
                            DeleteEnvironment);
  remove->add_option("NAME", options->name, "environment name")->required();
  remove->add_option("--version", options->version, "only this version (default: every version)")
      ->check(Positive());

  auto* predict = AddCommand(app, session, "predict",
                             "Predict where the missing objects of the recognized scenes are",
                             options, PredictCommand);
  predict->add_option("FILE", options->file, "query or demonstration JSON file")->required();
  AddPredictionOptions(*predict, *options);
  predict->add_option("--out", options->out,
                      "also write the predicted poses to this file (input of `nbv`)");

  auto* nbv =
      AddCommand(app, session, "nbv", "Where the robot should look next for predicted objects",
                 options, NextBestViewCommand);
  nbv->add_option("FILE", options->file,
                  "predicted-poses file ({\"poses\": [...]}, e.g. from `predict --out`), or a "
                  "query file whose objects are predicted from first")
      ->required();
  nbv->add_option("--env", options->name, "environment (occupancy map) name")->required();
  nbv->add_option("--env-version", options->version, "environment version (default: newest)")
      ->check(Positive());
  nbv->add_option("--robot", options->robot, "robot base X,Y,YAW (metres, degrees)")
      ->required()
      ->expected(3)
      ->delimiter(',');
  nbv->add_option("--pan", options->pan, "current pan, degrees");
  nbv->add_option("--tilt", options->tilt, "current tilt, degrees");
  nbv->add_option("--object-db", options->object_db,
                  "object database JSON whose normals replace the server's");
  AddPredictionOptions(*nbv, *options);
}

}  // namespace sightline::cli
