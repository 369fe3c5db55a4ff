// `recognize FILE.json`.

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clients/sightline/commands.h"
#include "clients/sightline/noise_arguments.h"
#include "clients/sightline/print.h"
#include "clients/sightline/recognize_input.h"
#include "formats/demonstration_file.h"
#include "sightline/v1/recognition.grpc.pb.h"

namespace sightline::cli {
namespace {

struct RecognizeOptions {
  std::string file;
  std::vector<std::string> categories;
  double min_confidence = 0;
  int max_instances = 0;  // 0: the server's default
  NoiseArguments noise;
};

void Recognize(Session& session, const RecognizeOptions& options) {
  v1::RecognizeRequest request;
  for (auto& object : ParseRecognizeInput(options.file, ReadInputFile(options.file))) {
    *request.add_objects() = std::move(object);
  }
  for (const auto& category : options.categories) request.add_categories(category);
  request.set_min_confidence(options.min_confidence);
  request.set_max_instances_per_category(options.max_instances);
  if (auto noise = DeclaredNoise(options.noise))
    *request.mutable_parameters()->mutable_detector_noise() = *noise;

  auto stub = v1::RecognitionService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::RecognizeResponse response;
  if (const auto status = stub->Recognize(&context, request, &response); !status.ok()) {
    throw RpcError(status);
  }
  std::cout << (session.options.json ? ToJson(response) : FormatRecognizeResponse(response));
}

}  // namespace

std::vector<v1::ObjectObservation> ParseRecognizeInput(const std::string& path,
                                                       const std::string& text) {
  try {
    // Peek at the top level only to choose the parser; the parsers report
    // every error, invalid JSON included.
    const auto document = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (document.is_discarded() || (document.is_object() && document.contains("objects"))) {
      return formats::ParseObjectsJson(text);
    }
    const auto scenes = formats::ParseDemonstrationJson(text);
    if (scenes.empty() || scenes.front().snapshots.empty()) {
      throw InputError(path + ": the demonstration file has no snapshot to recognize");
    }
    const auto& objects = scenes.front().snapshots.front().objects();
    return {objects.begin(), objects.end()};
  } catch (const formats::FormatError& e) {
    throw InputError(path + ": " + e.what());
  }
}

void AddRecognizeCommand(CLI::App& app, Session& session) {
  auto options = std::make_shared<RecognizeOptions>();
  auto* command = app.add_subcommand(
      "recognize",
      "Recognize scenes among the objects of a file ({\"objects\": [...]} or the first "
      "snapshot of a demonstration file)");
  command->add_option("FILE", options->file, "query or demonstration JSON file")->required();
  command->add_option("--category", options->categories,
                      "only these categories (repeatable; default: every model)");
  command
      ->add_option("--min-confidence", options->min_confidence,
                   "drop instances below this confidence, 0..1")
      ->check(CLI::Range(0.0, 1.0));
  command
      ->add_option("--max-instances", options->max_instances,
                   "instances per category (default 1; -1: all)")
      ->check(CLI::Range(-1, 1000000));
  AddNoiseArguments(*command, options->noise, "the token's, else each model's");
  command->callback([&session, options] {
    session.command = "recognize";
    session.action = [&session, options] { Recognize(session, *options); };
  });
}

}  // namespace sightline::cli
