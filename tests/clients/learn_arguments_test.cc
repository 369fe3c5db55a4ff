#include "clients/sightline/learn_arguments.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "clients/sightline/session.h"

namespace sightline::cli {
namespace {

// `sightline learn ARGS...` as far as the request it makes.
v1::LearnRequest Parse(const std::vector<std::string>& args) {
  CLI::App learn;
  LearnArguments arguments;
  AddLearnArguments(learn, arguments);
  std::vector<const char*> argv = {"learn"};
  for (const auto& arg : args) argv.push_back(arg.c_str());
  learn.parse(static_cast<int>(argv.size()), argv.data());
  return MakeLearnRequest(arguments);
}

// The message of the error the arguments raise; "" if they raise none.
std::string ErrorOf(const std::vector<std::string>& args) {
  try {
    Parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  } catch (const CommandError& e) {
    EXPECT_EQ(e.exit_code(), kExitUsage);
    return e.what();
  }
  return "";
}

TEST(LearnArguments, EveryOptionReachesTheRequest) {
  const v1::LearnRequest request = Parse(
      {"kitchen", "--topology",    "optimized", "--optimizer",       "annealing", "--seed",
       "42",      "--time-budget", "2.5",       "--max-evaluations", "100",       "--fp-weight",
       "3",       "--fn-weight",   "7",         "--runtime-weight",  "0.5",       "--bin-size",
       "0.05",    "--max-angle",   "20",        "--position-noise",  "0.01",      "--angle-noise",
       "2"});
  EXPECT_EQ(request.category(), "kitchen");
  EXPECT_EQ(request.strategy(), v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  EXPECT_EQ(request.optimizer(), v1::OPTIMIZER_SIMULATED_ANNEALING);
  EXPECT_EQ(request.seed(), 42u);
  EXPECT_EQ(request.time_budget_s(), 2.5);
  EXPECT_EQ(request.max_evaluations(), 100);
  EXPECT_EQ(request.false_positive_weight(), 3);
  EXPECT_EQ(request.false_negative_weight(), 7);
  EXPECT_EQ(request.runtime_weight(), 0.5);
  EXPECT_EQ(request.parameters().bin_size(), 0.05);
  EXPECT_EQ(request.parameters().max_angle_deg(), 20);
  EXPECT_EQ(request.parameters().detector_noise().position_m(), 0.01);
  EXPECT_EQ(request.parameters().detector_noise().angle_deg(), 2);
}

TEST(LearnArguments, ANoiseFieldIsSentOnlyWhenGivenAndZeroIsAValue) {
  EXPECT_FALSE(Parse({"c"}).parameters().has_detector_noise());
  const v1::DetectorNoise exact = Parse({"c", "--angle-noise", "0"}).parameters().detector_noise();
  EXPECT_TRUE(exact.has_angle_deg());
  EXPECT_EQ(exact.angle_deg(), 0);
  EXPECT_FALSE(exact.has_position_m());
  EXPECT_EQ(ErrorOf({"c", "--position-noise", "-0.01"}),
            "--position-noise: must be a number >= 0, got -0.01");
  EXPECT_EQ(ErrorOf({"c", "--angle-noise", "nan"}),
            "--angle-noise: must be a number >= 0, got nan");
}

TEST(LearnArguments, UnsetOptionsLeaveTheServerDefaults) {
  const v1::LearnRequest request = Parse({"kitchen"});
  EXPECT_EQ(request.strategy(), v1::TOPOLOGY_STRATEGY_UNSPECIFIED);
  EXPECT_EQ(request.optimizer(), v1::OPTIMIZER_UNSPECIFIED);
  EXPECT_EQ(request.seed(), 0u);
  EXPECT_EQ(request.time_budget_s(), 0);
  EXPECT_EQ(request.max_evaluations(), 0);
  EXPECT_EQ(request.false_positive_weight(), 0);
  EXPECT_EQ(request.false_negative_weight(), 0);
  EXPECT_EQ(request.runtime_weight(), 0);
  EXPECT_EQ(request.relations_size(), 0);
  EXPECT_EQ(request.parameters().bin_size(), 0);
  EXPECT_EQ(request.parameters().max_angle_deg(), 0);
}

TEST(LearnArguments, OptimizerSpellings) {
  EXPECT_EQ(Parse({"c", "--optimizer", "hill-climbing"}).optimizer(), v1::OPTIMIZER_HILL_CLIMBING);
  EXPECT_EQ(Parse({"c", "--optimizer", "annealing"}).optimizer(),
            v1::OPTIMIZER_SIMULATED_ANNEALING);
  EXPECT_EQ(Parse({"c", "--optimizer", "record-hunt"}).optimizer(), v1::OPTIMIZER_RECORD_HUNT);
  // The summary prints the spelling the option takes.
  EXPECT_EQ(OptimizerArgument(v1::OPTIMIZER_HILL_CLIMBING), "hill-climbing");
  EXPECT_EQ(OptimizerArgument(v1::OPTIMIZER_SIMULATED_ANNEALING), "annealing");
  EXPECT_EQ(OptimizerArgument(v1::OPTIMIZER_RECORD_HUNT), "record-hunt");
  EXPECT_EQ(OptimizerArgument(v1::OPTIMIZER_UNSPECIFIED), "");
}

TEST(LearnArguments, StrategiesAndExplicitPairsStillWork) {
  EXPECT_EQ(Parse({"c", "--topology", "heuristic"}).strategy(), v1::TOPOLOGY_STRATEGY_HEURISTIC);
  EXPECT_EQ(Parse({"c", "--topology", "star"}).strategy(), v1::TOPOLOGY_STRATEGY_STAR);
  const v1::LearnRequest pairs = Parse({"c", "--topology", "Cup#1:Plate#1,Plate#1:Knife#1"});
  EXPECT_EQ(pairs.strategy(), v1::TOPOLOGY_STRATEGY_EXPLICIT);
  EXPECT_EQ(pairs.relations_size(), 2);
  EXPECT_NE(ErrorOf({"c", "--topology", "Cup#1:Cup#1"}).find("relates an object to itself"),
            std::string::npos);
}

TEST(LearnArguments, IntegersAreDecimalAndInRange) {
  // CLI11 alone would read "010" as octal 8.
  EXPECT_EQ(Parse({"c", "--seed", "010"}).seed(), 10u);
  EXPECT_EQ(Parse({"c", "--seed", "18446744073709551615"}).seed(),
            std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(Parse({"c", "--max-evaluations", "2147483647"}).max_evaluations(),
            std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(ErrorOf({"c", "--seed", "18446744073709551616"}),
            "--seed: must be an integer from 0 to 18446744073709551615, got 18446744073709551616");
  EXPECT_EQ(ErrorOf({"c", "--max-evaluations", "2147483648"}),
            "--max-evaluations: must be an integer from 0 to 2147483647, got 2147483648");
  EXPECT_EQ(ErrorOf({"c", "--max-evaluations", "1.5"}),
            "--max-evaluations: must be an integer from 0 to 2147483647, got 1.5");
}

TEST(LearnArguments, BadValuesAreErrorsNamingTheOption) {
  EXPECT_EQ(ErrorOf({"c", "--optimizer", "genetic"}),
            "--optimizer: genetic not in {hill-climbing,annealing,record-hunt}");
  EXPECT_EQ(ErrorOf({"c", "--time-budget", "-1"}), "--time-budget: must be a number >= 0, got -1");
  EXPECT_EQ(ErrorOf({"c", "--time-budget", "inf"}),
            "--time-budget: must be a number >= 0, got inf");
  EXPECT_EQ(ErrorOf({"c", "--fp-weight", "-0.5"}), "--fp-weight: must be a number >= 0, got -0.5");
  EXPECT_EQ(ErrorOf({"c", "--fp-weight", "nan"}), "--fp-weight: must be a number >= 0, got nan");
  EXPECT_EQ(ErrorOf({"c", "--runtime-weight", "-2"}),
            "--runtime-weight: must be a number >= 0, got -2");
  EXPECT_EQ(ErrorOf({"c", "--max-evaluations", "-3"}),
            "--max-evaluations: must be an integer from 0 to 2147483647, got -3");
  // Without the check CLI11 would wrap -1 round to 2^64 - 1.
  EXPECT_EQ(ErrorOf({"c", "--seed", "-1"}),
            "--seed: must be an integer from 0 to 18446744073709551615, got -1");
  // Zero is "unset", not an error.
  EXPECT_EQ(ErrorOf({"c", "--time-budget", "0", "--fp-weight", "0", "--seed", "0"}), "");
}

TEST(LearnArguments, SelectionOptionsOnlyWithTheOptimizedStrategy) {
  EXPECT_EQ(ErrorOf({"c", "--topology", "star", "--seed", "3", "--fp-weight", "2"}),
            "--seed, --fp-weight: only for --topology optimized (the default), not with "
            "--topology star");
  EXPECT_EQ(ErrorOf({"c", "--topology", "Cup:Plate", "--optimizer", "annealing"}),
            "--optimizer: only for --topology optimized (the default), not with explicit pairs");
  EXPECT_NE(ErrorOf({"c", "--topology", "complete", "--time-budget", "5"}), "");
  EXPECT_NE(ErrorOf({"c", "--topology", "heuristic", "--max-evaluations", "5"}), "");
  EXPECT_NE(ErrorOf({"c", "--topology", "star", "--runtime-weight", "1"}), "");
  EXPECT_EQ(ErrorOf({"c", "--topology", "optimized", "--optimizer", "hill-climbing"}), "");
  EXPECT_EQ(ErrorOf({"c", "--optimizer", "hill-climbing", "--time-budget", "5"}), "");
}

}  // namespace
}  // namespace sightline::cli
