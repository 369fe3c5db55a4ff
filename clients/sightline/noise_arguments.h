#pragma once
// --position-noise and --angle-noise: a detector noise declared on the
// command line (learn, recognize, admin token create). Separate from the
// commands so parsing is testable without a server.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "sightline/v1/model.pb.h"

namespace sightline::cli {

// Unset values stay unset, so the next source's apply (docs/api.md).
struct NoiseArguments {
  std::optional<double> position_m;
  std::optional<double> angle_deg;
};

// Adds both options to `command`; `otherwise` says, in the help, where an
// unset value comes from ("the model's").
void AddNoiseArguments(CLI::App& command, NoiseArguments& arguments, const std::string& otherwise);

// The declared fields; nullopt when neither option was given.
std::optional<v1::DetectorNoise> DeclaredNoise(const NoiseArguments& arguments);

}  // namespace sightline::cli
