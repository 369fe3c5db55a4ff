#pragma once
// The `learn` command's arguments and the LearnRequest they make. Separate
// from the command so parsing is testable without a server.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "clients/sightline/noise_arguments.h"
#include "sightline/v1/model.pb.h"

namespace sightline::cli {

// Unset values stay 0 / "" so the request leaves them to the server's
// defaults.
struct LearnArguments {
  std::string category;
  std::string topology;  // see ApplyTopologyArgument
  double bin_size = 0;
  double max_angle_deg = 0;
  NoiseArguments noise;
  std::string optimizer;  // hill-climbing | annealing | record-hunt
  std::uint64_t seed = 0;
  double time_budget_s = 0;
  std::int32_t max_evaluations = 0;
  double fp_weight = 0;
  double fn_weight = 0;
  double runtime_weight = 0;
};

// Adds CATEGORY and the learning options to `learn`, with their checks: a
// bad value is a CLI::ParseError naming the option.
void AddLearnArguments(CLI::App& learn, LearnArguments& arguments);

// Throws CommandError (exit code 2) for a bad --topology, and for
// topology-selection options with a strategy other than optimized.
v1::LearnRequest MakeLearnRequest(const LearnArguments& arguments);

// The --optimizer spelling of `optimizer`; "" for UNSPECIFIED and for values
// newer than this client.
std::string OptimizerArgument(v1::Optimizer optimizer);

}  // namespace sightline::cli
