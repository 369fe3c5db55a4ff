// The CLI's behaviour before it talks to any server: help, usage errors and
// unreadable input files, with their exit codes (docs/cli.md). Everything
// that needs a server runs against the real sightlined in
// tests/integration/cli_end_to_end_test.cc; there are no fake services here.

#include <gtest/gtest.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clients/sightline/commands.h"
#include "tests/support/build_paths.h"

namespace sightline::cli {
namespace {

using testing::ExamplesDir;

const std::string kExamplesDir = ExamplesDir();
// Nothing listens on port 1; a command that got as far as an RPC would
// exit 5 (unavailable), so exit 2 shows it stopped before connecting.
const std::string kNoServer = "127.0.0.1:1";

struct Result {
  int exit_code;
  std::string out;
  std::string err;
};

Result RunCli(std::vector<std::string> args) {
  args.insert(args.begin(), {"sightline", "--server", kNoServer, "--timeout", "2"});
  std::vector<const char*> argv;
  for (const auto& arg : args) argv.push_back(arg.c_str());
  std::ostringstream out, err;
  auto* old_out = std::cout.rdbuf(out.rdbuf());
  auto* old_err = std::cerr.rdbuf(err.rdbuf());
  const int exit_code = RunSightline(static_cast<int>(argv.size()), argv.data());
  std::cout.rdbuf(old_out);
  std::cerr.rdbuf(old_err);
  return {exit_code, out.str(), err.str()};
}

TEST(Cli, HelpExitsZeroAndListsTheCommandsAndExitCodes) {
  const Result help = RunCli({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* command : {"upload", "import-asr", "demos", "demo", "delete-demo", "learn",
                              "job", "models", "model", "delete-model", "recognize"}) {
    EXPECT_NE(help.out.find(command), std::string::npos) << command;
  }
  EXPECT_NE(help.out.find("6  the learning job FAILED or was CANCELLED"), std::string::npos)
      << help.out;
}

TEST(Cli, CommandLineErrorsExitTwo) {
  EXPECT_EQ(RunCli({}).exit_code, 2);                            // no command
  EXPECT_EQ(RunCli({"frobnicate"}).exit_code, 2);                // unknown command
  EXPECT_EQ(RunCli({"models", "--no-such-flag"}).exit_code, 2);  // unknown flag
  EXPECT_EQ(RunCli({"learn"}).exit_code, 2);                     // missing CATEGORY
  EXPECT_EQ(RunCli({"learn", "c", "--bin-size", "0"}).exit_code, 2);
  EXPECT_EQ(RunCli({"recognize", "q.json", "--min-confidence", "2"}).exit_code, 2);
  EXPECT_EQ(RunCli({"--timeout", "-1", "models"}).exit_code, 2);
}

TEST(Cli, BadExplicitTopologyIsAUsageErrorNamingThePair) {
  const Result self = RunCli({"learn", "c", "--topology", "Cup#1:Plate#1,Cup#1:Cup#1"});
  EXPECT_EQ(self.exit_code, 2);
  EXPECT_NE(self.err.find("Cup#1:Cup#1"), std::string::npos) << self.err;
  EXPECT_EQ(RunCli({"learn", "c", "--topology", "Cup#1:Plate#1:Knife#1"}).exit_code, 2);
  EXPECT_EQ(RunCli({"learn", "c", "--topology", "Cup#1"}).exit_code, 2);
}

TEST(Cli, LearnHelpListsTheTopologySelectionOptions) {
  const Result help = RunCli({"learn", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option :
       {"--optimizer", "--seed", "--time-budget", "--max-evaluations", "--fp-weight",
        "--fn-weight", "--runtime-weight", "hill-climbing,annealing,record-hunt"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << "\n" << help.out;
  }
}

// Exit 2 rather than 5 also shows the CLI stopped before connecting.
TEST(Cli, BadTopologySelectionValuesExitTwoNamingTheOption) {
  const std::pair<std::vector<std::string>, std::string> cases[] = {
      {{"--optimizer", "genetic"},
       "--optimizer: genetic not in {hill-climbing,annealing,record-hunt}"},
      {{"--time-budget", "-5"}, "--time-budget: must be a number >= 0, got -5"},
      {{"--max-evaluations", "-1"},
       "--max-evaluations: must be an integer from 0 to 2147483647, got -1"},
      {{"--fp-weight", "-1"}, "--fp-weight: must be a number >= 0, got -1"},
      {{"--fn-weight", "-2"}, "--fn-weight: must be a number >= 0, got -2"},
      {{"--runtime-weight", "-0.1"}, "--runtime-weight: must be a number >= 0, got -0.1"},
      {{"--seed", "-1"}, "--seed: must be an integer from 0 to 18446744073709551615, got -1"},
      {{"--topology", "star", "--optimizer", "annealing"},
       "sightline: learn: INVALID_INPUT: --optimizer: only for --topology optimized"},
  };
  for (const auto& [options, message] : cases) {
    std::vector<std::string> args = {"learn", "c"};
    args.insert(args.end(), options.begin(), options.end());
    const Result result = RunCli(args);
    EXPECT_EQ(result.exit_code, 2) << message;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
}

TEST(Cli, ModelDotAndJsonExcludeEachOther) {
  const Result result = RunCli({"--json", "model", "m", "--dot"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.err, "sightline: model: INVALID_INPUT: --dot and --json exclude each other\n");
}

TEST(Cli, MalformedInputFileExitsTwoNamingTheFileBeforeConnecting) {
  const std::string query = kExamplesDir + "/queries/breakfast_complete.json";
  const Result wrong_kind = RunCli({"upload", query});
  EXPECT_EQ(wrong_kind.exit_code, 2);
  EXPECT_EQ(wrong_kind.err.rfind("sightline: upload: INVALID_INPUT: " + query + ": ", 0), 0u)
      << wrong_kind.err;
  EXPECT_EQ(wrong_kind.out, "");

  const Result missing = RunCli({"--json", "recognize", "/nonexistent/q.json"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err,
            "sightline: recognize: INVALID_INPUT: /nonexistent/q.json: cannot open file\n");
  const auto document = nlohmann::json::parse(missing.out);
  EXPECT_EQ(document["error"]["code"], "INVALID_INPUT");
}

TEST(Cli, IdempotencyKeyNeedsAFileOfOneCategory) {
  const Result result =
      RunCli({"upload", kExamplesDir + "/breakfast.json", "--idempotency-key", "k"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--idempotency-key needs a file of one category; this one has 2"),
            std::string::npos)
      << result.err;
}

TEST(Cli, UnreachableServerExitsFive) {
  const Result result = RunCli({"models"});
  EXPECT_EQ(result.exit_code, 5);
  EXPECT_EQ(result.err.rfind("sightline: models: UNAVAILABLE: ", 0), 0u) << result.err;
}

}  // namespace
}  // namespace sightline::cli
