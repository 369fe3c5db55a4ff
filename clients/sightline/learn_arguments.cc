#include "clients/sightline/learn_arguments.h"

#include <string_view>
#include <utility>
#include <vector>

#include "clients/sightline/session.h"
#include "clients/sightline/topology_arg.h"
#include "clients/sightline/validators.h"

namespace sightline::cli {
namespace {

constexpr std::pair<std::string_view, v1::Optimizer> kOptimizers[] = {
    {"hill-climbing", v1::OPTIMIZER_HILL_CLIMBING},
    {"annealing", v1::OPTIMIZER_SIMULATED_ANNEALING},
    {"record-hunt", v1::OPTIMIZER_RECORD_HUNT},
};

std::vector<std::string> OptimizerNames() {
  std::vector<std::string> names;
  for (const auto& [name, optimizer] : kOptimizers) names.emplace_back(name);
  return names;
}

}  // namespace

void AddLearnArguments(CLI::App& learn, LearnArguments& arguments) {
  learn.add_option("CATEGORY", arguments.category, "scene category")->required();
  learn.add_option("--topology", arguments.topology,
                   "star | complete | heuristic | optimized | PAIRS, a comma-separated list "
                   "TYPE[#ID]:TYPE[#ID],... (default: the server's, optimized)");
  AddNoiseArguments(learn, arguments.noise, "the server's; stored with the model");
  learn
      .add_option("--bin-size", arguments.bin_size,
                  "fixed recognition bin size, metres (default: derived from the detector noise)")
      ->check(Positive());
  learn
      .add_option("--max-angle", arguments.max_angle_deg,
                  "fixed recognition angle tolerance, degrees (default: derived from the "
                  "detector noise)")
      ->check(Positive());

  auto* group = learn.add_option_group(
      "topology selection",
      "for strategy optimized, the server's default; unset or 0: the server's defaults");
  group
      ->add_option("--optimizer", arguments.optimizer, "the local search that selects the topology")
      ->check(CLI::IsMember(OptimizerNames()));
  group->add_option("--seed", arguments.seed, "seed of the test configurations and the search")
      ->transform(NonNegativeInteger<std::uint64_t>());
  group->add_option("--time-budget", arguments.time_budget_s, "seconds the selection may take")
      ->check(NonNegative());
  group
      ->add_option("--max-evaluations", arguments.max_evaluations,
                   "distinct topologies the selection may evaluate")
      ->transform(NonNegativeInteger<std::int32_t>());
  group
      ->add_option("--fp-weight", arguments.fp_weight,
                   "weight of false positives in the cost the search minimizes")
      ->check(NonNegative());
  group
      ->add_option("--fn-weight", arguments.fn_weight,
                   "weight of the share of valid configurations rejected, in the same cost")
      ->check(NonNegative());
  group
      ->add_option("--runtime-weight", arguments.runtime_weight,
                   "weight of recognition time in the cost the search minimizes")
      ->check(NonNegative());
}

v1::LearnRequest MakeLearnRequest(const LearnArguments& arguments) {
  v1::LearnRequest request;
  request.set_category(arguments.category);
  if (!arguments.topology.empty()) ApplyTopologyArgument(arguments.topology, &request);
  request.mutable_parameters()->set_bin_size(arguments.bin_size);
  request.mutable_parameters()->set_max_angle_deg(arguments.max_angle_deg);
  if (auto noise = DeclaredNoise(arguments.noise))
    *request.mutable_parameters()->mutable_detector_noise() = *noise;
  for (const auto& [name, optimizer] : kOptimizers) {
    if (arguments.optimizer == name) request.set_optimizer(optimizer);
  }
  request.set_seed(arguments.seed);
  request.set_time_budget_s(arguments.time_budget_s);
  request.set_max_evaluations(arguments.max_evaluations);
  request.set_false_positive_weight(arguments.fp_weight);
  request.set_false_negative_weight(arguments.fn_weight);
  request.set_runtime_weight(arguments.runtime_weight);

  // The server rejects these for other strategies too; saying so here names
  // the options and spares the round trip.
  const std::pair<const char*, bool> selection[] = {
      {"--optimizer", !arguments.optimizer.empty()},
      {"--seed", arguments.seed != 0},
      {"--time-budget", arguments.time_budget_s != 0},
      {"--max-evaluations", arguments.max_evaluations != 0},
      {"--fp-weight", arguments.fp_weight != 0},
      {"--fn-weight", arguments.fn_weight != 0},
      {"--runtime-weight", arguments.runtime_weight != 0},
  };
  std::string given;
  for (const auto& [name, set] : selection) {
    if (set) given += (given.empty() ? "" : ", ") + std::string(name);
  }
  const bool optimized = request.strategy() == v1::TOPOLOGY_STRATEGY_OPTIMIZED ||
                         request.strategy() == v1::TOPOLOGY_STRATEGY_UNSPECIFIED;
  if (!given.empty() && !optimized) {
    const bool pairs = request.strategy() == v1::TOPOLOGY_STRATEGY_EXPLICIT;
    throw CommandError(kExitUsage, "INVALID_INPUT",
                       given + ": only for --topology optimized (the default), not with " +
                           (pairs ? "explicit pairs" : "--topology " + arguments.topology));
  }
  return request;
}

std::string OptimizerArgument(v1::Optimizer optimizer) {
  for (const auto& [name, value] : kOptimizers) {
    if (value == optimizer) return std::string(name);
  }
  return "";
}

}  // namespace sightline::cli
