// The real `sightline` CLI against the real sightlined on the bundled
// examples (examples/README.md): what it prints, what the server stores, and
// the exit codes of docs/cli.md.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <functional>
#include <optional>
#include <set>

#include "tests/formats/asr_recording_writer.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/build_paths.h"

namespace sightline::integration {
namespace {

using testing::CliProgram;

using nlohmann::json;

class CliEndToEnd : public ServerTest {
 protected:
  const std::string breakfast_file_ = (kExamplesDir / "breakfast.json").string();

  json CliJson(std::vector<std::string> args) {
    args.insert(args.begin(), "--json");
    const CliResult result = Cli(args);
    EXPECT_EQ(result.code(), 0) << result.err;
    json document = json::parse(result.out, nullptr, /*allow_exceptions=*/false);
    EXPECT_FALSE(document.is_discarded()) << "not JSON:\n" << result.out;
    return document;
  }

  // Star unless told otherwise: most tests need a model, not a selected
  // topology, and the default selection takes ten times longer under the
  // sanitizers.
  void LearnWithCli(const std::string& category,
                    std::vector<std::string> flags = {"--topology", "star"}) {
    flags.insert(flags.begin(), {"learn", category});
    const CliResult result = Cli(flags);
    ASSERT_EQ(result.code(), 0) << result.err;
  }

  std::string WriteFile(const std::string& name, const std::string& text) {
    const auto path = dir() / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }
};

// A small pattern language for CLI output (std::regex trips GCC 12's
// -Wmaybe-uninitialized under the sanitizers): literal text, with
// {hex16} / {hex64} for exactly that many lowercase hex digits, {num} for
// one or more digits and dots, and {ws} for one or more spaces. Returns the
// texts of the placeholders if `text` matches from its start (and, unless
// `prefix`, to its end).
std::optional<std::vector<std::string>> MatchAt(const std::string& text, std::size_t at,
                                                const std::string& pattern, bool prefix) {
  std::vector<std::string> captures;
  std::size_t t = at, p = 0;
  auto is_hex = [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); };
  while (p < pattern.size()) {
    if (pattern[p] == '{') {
      const std::size_t close = pattern.find('}', p);
      const std::string name = pattern.substr(p + 1, close - p - 1);
      std::size_t end = t;
      if (name == "hex16" || name == "hex64") {
        const std::size_t length = name == "hex16" ? 16 : 64;
        while (end < text.size() && end - t < length && is_hex(text[end])) ++end;
        if (end - t != length || (end < text.size() && is_hex(text[end]))) return std::nullopt;
      } else if (name == "num") {
        while (end < text.size() &&
               (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.'))
          ++end;
      } else if (name == "ws") {
        while (end < text.size() && text[end] == ' ') ++end;
      }
      if (end == t) return std::nullopt;
      captures.push_back(text.substr(t, end - t));
      t = end;
      p = close + 1;
    } else {
      if (t >= text.size() || text[t] != pattern[p]) return std::nullopt;
      ++t;
      ++p;
    }
  }
  if (!prefix && t != text.size()) return std::nullopt;
  return captures;
}
std::optional<std::vector<std::string>> Match(const std::string& text, const std::string& pattern) {
  return MatchAt(text, 0, pattern, false);
}
bool StartsWith(const std::string& text, const std::string& pattern) {
  return MatchAt(text, 0, pattern, true).has_value();
}
bool Contains(const std::string& text, const std::string& pattern) {
  for (std::size_t at = 0; at < text.size(); ++at) {
    if (MatchAt(text, at, pattern, true)) return true;
  }
  return false;
}

std::string Ref(const json& ref) { return ref.value("type", "") + "#" + ref.value("id", ""); }

std::set<std::string> Refs(const json& refs) {
  std::set<std::string> out;
  for (const auto& ref : refs) out.insert(Ref(ref));
  return out;
}

// Every (model slot, input index) an instance and its sub-instances matched.
void CollectMatches(const json& instance, std::vector<std::pair<std::string, int>>& out) {
  for (const auto& match : instance.value("matchedObjects", json::array())) {
    out.emplace_back(Ref(match["modelObject"]), match.value("inputIndex", -1));
  }
  for (const auto& sub : instance.value("subInstances", json::array())) CollectMatches(sub, out);
}

TEST_F(CliEndToEnd, UploadBreakfastStoresTwoCategoriesAndReuploadIsANoOpWithTheSameIds) {
  const CliResult first = Cli({"upload", breakfast_file_});
  ASSERT_EQ(first.code(), 0) << first.err;
  const auto ids = Match(first.out,
                         "demo-{hex16}  breakfast_setting  60 snapshots, 6 objects\n"
                         "demo-{hex16}  coffee_corner  60 snapshots, 4 objects\n");
  ASSERT_TRUE(ids) << first.out;
  const std::string breakfast_id = "demo-" + (*ids)[0], coffee_id = "demo-" + (*ids)[1];

  // `demos` lists exactly these two, as a table and as JSON.
  const CliResult table = Cli({"demos"});
  ASSERT_EQ(table.code(), 0) << table.err;
  EXPECT_TRUE(table.out.starts_with("ID ")) << table.out;
  EXPECT_NE(table.out.find(breakfast_id + "  breakfast_setting  60 "), std::string::npos)
      << table.out;
  EXPECT_NE(table.out.find(coffee_id + "  coffee_corner "), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("sightline-make-examples seed 1"), std::string::npos) << table.out;

  json listed = CliJson({"demos"});
  ASSERT_EQ(listed["demonstrations"].size(), 2u) << listed.dump(2);
  std::map<std::string, json> by_category;
  for (const auto& d : listed["demonstrations"]) by_category[d["category"]] = d;
  EXPECT_EQ(by_category["breakfast_setting"]["id"], breakfast_id);
  EXPECT_EQ(by_category["coffee_corner"]["id"], coffee_id);
  EXPECT_EQ(by_category["breakfast_setting"]["snapshotCount"], 60);
  EXPECT_EQ(by_category["coffee_corner"]["objectCount"], 4);
  // The default key: hex SHA-256 of category and snapshots (docs/cli.md).
  EXPECT_TRUE(
      Match(by_category["breakfast_setting"]["idempotencyKey"].get<std::string>(), "{hex64}"));
  EXPECT_EQ(CliJson({"demos", "--category", "coffee_corner"})["demonstrations"].size(), 1u);

  // `demo ID`: the object types of the file went along with the upload.
  const json demo = CliJson({"demo", breakfast_id});
  EXPECT_EQ(demo["source"], "sightline-make-examples seed 1");
  ASSERT_EQ(demo["objectTypes"].size(), 6u);
  for (const auto& type : demo["objectTypes"]) {
    const bool axial = type["type"] == "Plate" || type["type"] == "Cup";
    EXPECT_EQ(type["symmetry"], axial ? "SYMMETRY_AXIAL" : "SYMMETRY_NONE") << type.dump();
  }

  // The same file again: the same demonstrations, nothing new stored.
  const json again = CliJson({"upload", breakfast_file_});
  ASSERT_EQ(again["demonstrations"].size(), 2u);
  EXPECT_EQ(again["demonstrations"][0]["id"], breakfast_id);
  EXPECT_EQ(again["demonstrations"][1]["id"], coffee_id);
  EXPECT_EQ(ListDemonstrations().size(), 2u);
}

TEST_F(CliEndToEnd, LearnWithDefaultTopologyAndWithStarThenModelsAndModelShowThem) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);

  const CliResult learned = Cli({"learn", "breakfast_setting"});
  ASSERT_EQ(learned.code(), 0) << learned.err;
  // The default chooses the relations: the summary says how well they did.
  EXPECT_TRUE(StartsWith(learned.out,
                         "learned breakfast_setting version 1 (job-{hex16})\n"
                         "  strategy         optimized\n"
                         "  optimizer        hill-climbing\n"))
      << learned.out;
  EXPECT_NE(learned.out.find("  snapshots        60\n"), std::string::npos) << learned.out;
  EXPECT_NE(learned.out.find("  objects          6\n"), std::string::npos) << learned.out;
  EXPECT_TRUE(
      Contains(learned.out, "  false positives  {num}% of {num} invalid test configurations\n"))
      << learned.out;
  EXPECT_TRUE(Contains(learned.out, "  evaluations      {num}\n")) << learned.out;
  // stderr is a file: the progress is one line per change, with the search's
  // figures, ending complete.
  EXPECT_NE(learned.err.find("100%"), std::string::npos) << learned.err;
  EXPECT_TRUE(Contains(learned.err, "search{ws}[")) << learned.err;
  EXPECT_TRUE(Contains(learned.err, "iteration {num}")) << learned.err;

  const CliResult star = Cli({"learn", "breakfast_setting", "--topology", "star"});
  ASSERT_EQ(star.code(), 0) << star.err;
  EXPECT_TRUE(star.out.starts_with("learned breakfast_setting version 2 (job-")) << star.out;
  EXPECT_NE(star.out.find("  strategy         star\n"), std::string::npos) << star.out;
  EXPECT_NE(star.out.find("  relations        5\n"), std::string::npos) << star.out;

  // `models`: the newest version of each model; `models NAME`: every version.
  const CliResult table = Cli({"models"});
  ASSERT_EQ(table.code(), 0) << table.err;
  EXPECT_TRUE(Contains(table.out, "\nbreakfast_setting{ws}2{ws}6{ws}{num}{ws}star ")) << table.out;
  const json all = CliJson({"models", "breakfast_setting"});
  ASSERT_EQ(all["models"].size(), 2u) << all.dump(2);
  std::set<std::string> versions;
  for (const auto& model : all["models"]) versions.insert(model["version"]);  // int64: strings
  EXPECT_EQ(versions, (std::set<std::string>{"1", "2"}));

  // `model NAME`: the newest, with objects, topology and the ISM tree.
  const CliResult shown = Cli({"model", "breakfast_setting"});
  ASSERT_EQ(shown.code(), 0) << shown.err;
  EXPECT_TRUE(StartsWith(shown.out, "model{ws}breakfast_setting\nversion{ws}2\n")) << shown.out;
  EXPECT_NE(shown.out.find("objects (6):"), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("topology (5 pairs): "), std::string::npos) << shown.out;
  EXPECT_NE(shown.out.find("ISM tree (1 ISM):\n  breakfast_setting  reference "), std::string::npos)
      << shown.out;
  for (const char* object : {"Placemat#1", "Plate#1", "Cup#1", "Knife#1", "Fork#1", "Spoon#1"}) {
    EXPECT_NE(shown.out.find(object), std::string::npos) << object << "\n" << shown.out;
  }

  const json first = CliJson({"model", "breakfast_setting", "--version", "1"});
  EXPECT_EQ(first["version"], "1");
  EXPECT_EQ(first["summary"]["strategy"], "TOPOLOGY_STRATEGY_OPTIMIZED");
  EXPECT_GE(first["topology"].size(), 5u);
  EXPECT_LT(first["topology"].size(), 15u) << "fewer relations than the complete topology";
  EXPECT_GE(first["summary"]["falsePositiveRate"].get<double>(), 0.0);

  // `--dot`: Graphviz of the topology and the ISM tree.
  const CliResult dot = Cli({"model", "breakfast_setting", "--dot"});
  ASSERT_EQ(dot.code(), 0) << dot.err;
  EXPECT_TRUE(dot.out.starts_with("digraph ")) << dot.out;
  EXPECT_NE(dot.out.find("cluster_topology"), std::string::npos) << dot.out;
  EXPECT_NE(dot.out.find("cluster_tree"), std::string::npos) << dot.out;
  EXPECT_NE(dot.out.find("Placemat#1"), std::string::npos) << dot.out;
  EXPECT_EQ(first["objects"].size(), 6u);
  EXPECT_GE(first["isms"].size(), 1u);
  EXPECT_EQ(first["demonstrationIds"].size(), 1u);
}

TEST_F(CliEndToEnd, LearnWithExplicitTopologyAndParametersStoresThemInTheModel) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  const CliResult result =
      Cli({"learn", "breakfast_setting", "--topology",
           "Cup#1:Plate#1,Plate#1:Knife#1,Knife#1:Fork#1,Fork#1:Spoon#1,Placemat#1:Plate#1",
           "--bin-size", "0.05", "--max-angle", "20"});
  ASSERT_EQ(result.code(), 0) << result.err;
  EXPECT_TRUE(StartsWith(result.out,
                         "learned breakfast_setting version 1 (job-{hex16})\n"
                         "  strategy         explicit\n"))
      << result.out;

  const json model = CliJson({"model", "breakfast_setting"});
  EXPECT_EQ(model["summary"]["strategy"], "TOPOLOGY_STRATEGY_EXPLICIT");
  EXPECT_EQ(model["parameters"]["binSize"], 0.05);
  EXPECT_EQ(model["parameters"]["maxAngleDeg"], 20.0);
  std::set<std::set<std::string>> pairs;
  for (const auto& relation : model["topology"])
    pairs.insert({Ref(relation["a"]), Ref(relation["b"])});
  EXPECT_EQ(pairs, (std::set<std::set<std::string>>{{"Cup#1", "Plate#1"},
                                                    {"Plate#1", "Knife#1"},
                                                    {"Knife#1", "Fork#1"},
                                                    {"Fork#1", "Spoon#1"},
                                                    {"Placemat#1", "Plate#1"}}));
}

TEST_F(CliEndToEnd, LearnNoWaitPrintsTheQueuedJobAndJobShowsItSucceeding) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  const json started = CliJson({"learn", "breakfast_setting", "--topology", "star", "--no-wait"});
  const std::string id = started.value("id", "");
  ASSERT_TRUE(Match(id, "job-{hex16}")) << started.dump(2);
  EXPECT_EQ(started["state"], "JOB_STATE_QUEUED");
  EXPECT_EQ(started["request"]["strategy"], "TOPOLOGY_STRATEGY_STAR");

  json job;
  EXPECT_TRUE(PollUntil(
      [&] {
        job = CliJson({"job", id});
        return job.value("state", "") == "JOB_STATE_SUCCEEDED" ||
               job.value("state", "") == "JOB_STATE_FAILED";
      },
      kJobTimeout, std::chrono::milliseconds(100)));
  EXPECT_EQ(job["state"], "JOB_STATE_SUCCEEDED") << job.dump(2);
  EXPECT_EQ(job["modelVersion"], "1");
  EXPECT_EQ(job["summary"]["strategy"], "TOPOLOGY_STRATEGY_STAR");

  const CliResult human = Cli({"job", id});
  ASSERT_EQ(human.code(), 0) << human.err;
  EXPECT_NE(human.out.find("succeeded"), std::string::npos) << human.out;
}

TEST_F(CliEndToEnd, RecognizeCompleteQueryFindsBreakfastWithAllSixObjects) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  LearnWithCli("breakfast_setting");

  const CliResult human = Cli({"recognize", ExampleQueryPath("breakfast_complete")});
  ASSERT_EQ(human.code(), 0) << human.err;
  const auto header = MatchAt(
      human.out, 0, "breakfast_setting  version 1  confidence {num}%  coverage 6/6\n", true);
  ASSERT_TRUE(header) << human.out;
  EXPECT_GE(std::stod((*header)[0]), 99.0) << human.out;
  EXPECT_EQ(human.out.find("missing"), std::string::npos) << human.out;

  const json response = CliJson({"recognize", ExampleQueryPath("breakfast_complete")});
  ASSERT_EQ(response["instances"].size(), 1u) << response.dump(2);
  const json& instance = response["instances"][0];
  EXPECT_EQ(instance["category"], "breakfast_setting");
  EXPECT_EQ(instance["modelVersion"], "1");
  EXPECT_GE(instance["confidence"].get<double>(), 0.99);
  EXPECT_EQ(instance["matchedObjects"].size(), 6u);
  EXPECT_TRUE(instance["missingObjects"].empty());
  std::set<int> inputs;
  for (const auto& match : instance["matchedObjects"]) {
    inputs.insert(match["inputIndex"].get<int>());
    // Each slot got the input object of its own (type, id).
    EXPECT_EQ(Ref(match["modelObject"]), Ref(match["inputObject"])) << match.dump();
  }
  EXPECT_EQ(inputs, (std::set<int>{0, 1, 2, 3, 4, 5}));
}

TEST_F(CliEndToEnd, RecognizePartialQueryReportsCupAndSpoonMissingWithCoverageFourOfSix) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  LearnWithCli("breakfast_setting");

  const CliResult human = Cli({"recognize", ExampleQueryPath("breakfast_partial")});
  ASSERT_EQ(human.code(), 0) << human.err;
  EXPECT_TRUE(human.out.starts_with("breakfast_setting  version 1  confidence ")) << human.out;
  EXPECT_NE(human.out.find("coverage 4/6\n"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("  missing    Cup#1, Spoon#1\n"), std::string::npos) << human.out;

  const json response = CliJson({"recognize", ExampleQueryPath("breakfast_partial")});
  ASSERT_GE(response["instances"].size(), 1u) << response.dump(2);
  const json& instance = response["instances"][0];
  EXPECT_EQ(Refs(instance["missingObjects"]), (std::set<std::string>{"Cup#1", "Spoon#1"}));
  EXPECT_EQ(instance["matchedObjects"].size(), 4u);
  EXPECT_NEAR(instance["coverage"].get<double>(), 4.0 / 6.0, 1e-9);
  // Four of six objects in their demonstrated places: confidence is their
  // share, whatever topology the default learning chose.
  EXPECT_NEAR(instance["confidence"].get<double>(), 4.0 / 6.0, 1e-9);
}

TEST_F(CliEndToEnd, RecognizeClutteredQueryUsesNoClutterObjectAndNotTheFarCup) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  LearnWithCli("breakfast_setting");

  // Inputs 0..3 are the setting (Plate, Cup, Knife, Fork), 4..15 the
  // clutter, 16 the far cup without an id (examples/README.md).
  const auto objects = ExampleQuery("breakfast_cluttered");
  ASSERT_EQ(objects.size(), 17u);
  ASSERT_EQ(objects[1].type(), "Cup");
  ASSERT_EQ(objects[16].type(), "Cup");
  ASSERT_EQ(objects[16].id(), "");

  const json response =
      CliJson({"recognize", ExampleQueryPath("breakfast_cluttered"), "--max-instances", "-1"});
  ASSERT_GE(response["instances"].size(), 1u) << response.dump(2);
  const json& best = response["instances"][0];
  EXPECT_EQ(best["category"], "breakfast_setting");
  EXPECT_EQ(Refs(best["missingObjects"]), (std::set<std::string>{"Placemat#1", "Spoon#1"}))
      << best.dump(2);
  std::vector<std::pair<std::string, int>> matches;
  CollectMatches(best, matches);
  std::map<std::string, int> slot_input;
  for (const auto& [slot, input] : matches) {
    EXPECT_LT(input, 4) << slot << " matched clutter input " << input;
    slot_input[slot] = input;
  }
  EXPECT_EQ(slot_input, (std::map<std::string, int>{
                            {"Plate#1", 0}, {"Cup#1", 1}, {"Knife#1", 2}, {"Fork#1", 3}}));

  const CliResult human = Cli({"recognize", ExampleQueryPath("breakfast_cluttered")});
  ASSERT_EQ(human.code(), 0) << human.err;
  EXPECT_NE(human.out.find("coverage 4/6\n"), std::string::npos) << human.out;
}

TEST_F(CliEndToEnd, RecognizeTwoScenesHonoursCategoryMinConfidenceAndMaxInstances) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  LearnWithCli("breakfast_setting");
  LearnWithCli("coffee_corner");

  const json both = CliJson({"recognize", ExampleQueryPath("coffee_and_breakfast")});
  ASSERT_EQ(both["instances"].size(), 2u) << both.dump(2);
  std::map<std::string, json> by_category;
  for (const auto& instance : both["instances"]) by_category[instance["category"]] = instance;
  ASSERT_TRUE(by_category.contains("breakfast_setting") && by_category.contains("coffee_corner"));
  EXPECT_EQ(by_category["breakfast_setting"]["matchedObjects"].size(), 6u);
  EXPECT_EQ(by_category["coffee_corner"]["matchedObjects"].size(), 4u);
  std::set<std::string> coffee_inputs;
  for (const auto& match : by_category["coffee_corner"]["matchedObjects"]) {
    coffee_inputs.insert(Ref(match["inputObject"]));
  }
  EXPECT_TRUE(coffee_inputs.contains("Cup#2")) << by_category["coffee_corner"].dump(2);
  EXPECT_GE(both["instances"][0]["confidence"].get<double>(),
            both["instances"][1]["confidence"].get<double>());

  const json only_coffee = CliJson(
      {"recognize", ExampleQueryPath("coffee_and_breakfast"), "--category", "coffee_corner"});
  ASSERT_EQ(only_coffee["instances"].size(), 1u);
  EXPECT_EQ(only_coffee["instances"][0]["category"], "coffee_corner");

  // The partial breakfast is 4/6; a 0.9 floor drops it.
  const CliResult none = Cli({"recognize", ExampleQueryPath("breakfast_partial"), "--category",
                              "breakfast_setting", "--min-confidence", "0.9"});
  ASSERT_EQ(none.code(), 0) << none.err;
  EXPECT_EQ(none.out, "no scene recognized\n");

  const json all = CliJson({"recognize", ExampleQueryPath("breakfast_partial"), "--category",
                            "breakfast_setting", "--max-instances", "-1"});
  EXPECT_GE(all["instances"].size(), 1u);
}

TEST_F(CliEndToEnd, RecognizeOfADemonstrationFileUsesItsFirstSnapshot) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  LearnWithCli("breakfast_setting");
  const auto first_snapshot = ExampleDemonstrations().front().snapshots.front();
  const json response = CliJson({"recognize", breakfast_file_, "--category", "breakfast_setting"});
  ASSERT_EQ(response["instances"].size(), 1u) << response.dump(2);
  std::vector<std::pair<std::string, int>> matches;
  CollectMatches(response["instances"][0], matches);
  std::set<int> inputs;
  for (const auto& [slot, input] : matches) inputs.insert(input);
  EXPECT_EQ(static_cast<int>(inputs.size()), first_snapshot.objects_size());
}

TEST_F(CliEndToEnd, UnknownModelOrDemonstrationExitsThreeWithNotFound) {
  const CliResult model = Cli({"model", "kitchen"});
  EXPECT_EQ(model.code(), 3) << model.err;
  EXPECT_TRUE(model.err.starts_with("sightline: model: NOT_FOUND: ")) << model.err;
  EXPECT_EQ(model.out, "");

  const CliResult json_model = Cli({"--json", "model", "kitchen"});
  EXPECT_EQ(json_model.code(), 3);
  const json error = json::parse(json_model.out);
  EXPECT_EQ(error["error"]["code"], "NOT_FOUND");
  EXPECT_NE(error["error"]["message"].get<std::string>().find("kitchen"), std::string::npos);

  const CliResult demo = Cli({"demo", "demo-0000000000000000"});
  EXPECT_EQ(demo.code(), 3) << demo.err;
  EXPECT_TRUE(demo.err.starts_with("sightline: demo: NOT_FOUND: ")) << demo.err;

  const CliResult job = Cli({"job", "job-0000000000000000"});
  EXPECT_EQ(job.code(), 3) << job.err;

  const CliResult recognize =
      Cli({"recognize", ExampleQueryPath("breakfast_complete"), "--category", "kitchen"});
  EXPECT_EQ(recognize.code(), 3) << recognize.err;
  EXPECT_TRUE(recognize.err.starts_with("sightline: recognize: NOT_FOUND: categories[0]: "))
      << recognize.err;
}

TEST_F(CliEndToEnd, MalformedOrMissingFileExitsTwoNamingTheFileAndUploadsNothing) {
  // A query file is not a demonstration file.
  const std::string query = ExampleQueryPath("breakfast_complete");
  const CliResult wrong_kind = Cli({"upload", query});
  EXPECT_EQ(wrong_kind.code(), 2) << wrong_kind.err;
  EXPECT_TRUE(wrong_kind.err.starts_with("sightline: upload: INVALID_INPUT: " + query + ": "))
      << wrong_kind.err;

  const std::string broken = WriteFile("broken.json", "{\"scenes\": [{\"category\": ");
  const CliResult truncated = Cli({"upload", broken});
  EXPECT_EQ(truncated.code(), 2) << truncated.err;
  EXPECT_TRUE(truncated.err.starts_with("sightline: upload: INVALID_INPUT: " + broken + ": "))
      << truncated.err;

  const CliResult json_error = Cli({"--json", "recognize", broken});
  EXPECT_EQ(json_error.code(), 2);
  EXPECT_EQ(json::parse(json_error.out)["error"]["code"], "INVALID_INPUT");

  const std::string missing = (dir() / "no-such-file.json").string();
  const CliResult absent = Cli({"upload", missing});
  EXPECT_EQ(absent.code(), 2) << absent.err;
  EXPECT_NE(absent.err.find(missing), std::string::npos) << absent.err;

  // A NaN would be refused by the server; the CLI refuses it first.
  const std::string nan_query = WriteFile(
      "nan.json",
      R"({"objects": [{"type": "Cup", "id": "1", "position": [0, 0, "nan"], "orientation": [1, 0, 0, 0]}]})");
  EXPECT_EQ(Cli({"recognize", nan_query}).code(), 2);

  EXPECT_TRUE(ListDemonstrations().empty());
}

TEST_F(CliEndToEnd, NoServerListeningExitsFiveWithUnavailable) {
  // A port nobody listens on: bound to find it free, then closed.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  socklen_t size = sizeof address;
  ASSERT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size), 0);
  const int port = ntohs(address.sin_port);
  close(fd);

  const CliResult result =
      RawCli({"--server", "127.0.0.1:" + std::to_string(port), "--timeout", "5", "models"});
  EXPECT_EQ(result.code(), 5) << result.err;
  EXPECT_TRUE(result.err.starts_with("sightline: models: UNAVAILABLE: ")) << result.err;

  // And a server that was there and is gone.
  const std::string address_before = server().address();
  StopServer();
  const CliResult gone = RawCli({"--server", address_before, "--timeout", "5", "--json", "demos"});
  EXPECT_EQ(gone.code(), 5) << gone.err;
  EXPECT_EQ(json::parse(gone.out)["error"]["code"], "UNAVAILABLE");
  StartServer();  // TearDown checks a server is alive
}

TEST_F(CliEndToEnd, RejectedLearnExitsFourAndAFailedJobExitsSix) {
  const CliResult never = Cli({"learn", "never_uploaded"});
  EXPECT_EQ(never.code(), 4) << never.err;
  EXPECT_TRUE(never.err.starts_with("sightline: learn: FAILED_PRECONDITION: category: "))
      << never.err;

  const CliResult bad_name = Cli({"learn", "no spaces allowed"});
  EXPECT_EQ(bad_name.code(), 4) << bad_name.err;
  EXPECT_TRUE(bad_name.err.starts_with("sightline: learn: INVALID_ARGUMENT: category: "))
      << bad_name.err;

  // One snapshot uploads fine but cannot be learned from: the job fails.
  const std::string single = WriteFile(
      "single.json", formats::WriteDemonstrationJson({SyntheticScene("single_snapshot", 1, 3)}));
  const CliResult uploaded = Cli({"upload", single});
  ASSERT_EQ(uploaded.code(), 0) << uploaded.err;
  const CliResult failed = Cli({"learn", "single_snapshot"});
  EXPECT_EQ(failed.code(), 6) << failed.err;
  EXPECT_TRUE(Contains(
      failed.err, "sightline: learn: FAILED_PRECONDITION: job job-{hex16} failed: snapshots: "))
      << failed.err;
  // With --json the final Job is the document, not an error.
  const CliResult failed_json = Cli({"--json", "learn", "single_snapshot"});
  EXPECT_EQ(failed_json.code(), 6);
  const json job = json::parse(failed_json.out);
  EXPECT_EQ(job["state"], "JOB_STATE_FAILED");
  EXPECT_EQ(job["errorCode"], static_cast<int>(grpc::StatusCode::FAILED_PRECONDITION));
}

TEST_F(CliEndToEnd, LearnWithSelectionOptionsPassesThemToTheServer) {
  ASSERT_EQ(Cli({"upload", breakfast_file_}).code(), 0);
  const json job = CliJson({"learn", "coffee_corner", "--topology", "optimized", "--optimizer",
                            "hill-climbing", "--seed", "9", "--max-evaluations", "25"});
  EXPECT_EQ(job["state"], "JOB_STATE_SUCCEEDED") << job.dump(2);
  EXPECT_EQ(job["request"]["optimizer"], "OPTIMIZER_HILL_CLIMBING");
  EXPECT_EQ(job["request"]["seed"], "9");
  EXPECT_EQ(job["summary"]["optimizer"], "OPTIMIZER_HILL_CLIMBING");
  EXPECT_LE(job["summary"]["evaluations"].get<int>(), 25);
  // An option the strategy does not take is the CLI's usage error.
  const CliResult wrong = Cli({"learn", "coffee_corner", "--topology", "star", "--seed", "9"});
  EXPECT_EQ(wrong.code(), 2) << wrong.err;
  EXPECT_NE(wrong.err.find("--seed"), std::string::npos) << wrong.err;
}

TEST_F(CliEndToEnd, DemosReadsEveryPageOfMoreThanAThousandDemonstrations) {
  // The CLI asks for pages of 1000; 1001 demonstrations need two.
  constexpr int kCount = 1001;
  for (int i = 0; i < kCount; ++i) {
    formats::DemonstrationUpload scene;
    scene.header.set_category("paged");
    for (int s = 0; s < 2; ++s)
      *scene.snapshots.emplace_back().add_objects() = Object("Cup", "1", i, s, 0);
    v1::Demonstration stored;
    const grpc::Status status = Upload(UploadMessages(scene), &stored);
    ASSERT_TRUE(status.ok()) << i << ": " << StatusText(status);
  }
  const json listed = CliJson({"demos", "--category", "paged"});
  ASSERT_EQ(listed["demonstrations"].size(), static_cast<std::size_t>(kCount));
  std::set<std::string> ids;
  for (const auto& d : listed["demonstrations"]) ids.insert(d["id"]);
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(kCount)) << "a page was read twice";
  EXPECT_EQ(listed["nextPageToken"], "");

  const CliResult table = Cli({"demos"});
  ASSERT_EQ(table.code(), 0) << table.err;
  EXPECT_EQ(std::count(table.out.begin(), table.out.end(), '\n'), kCount + 1);  // + the header
}

TEST_F(CliEndToEnd, SameIdempotencyKeyWithOtherContentIsAlreadyExistsAndExitsFour) {
  const std::string first =
      WriteFile("one.json", formats::WriteDemonstrationJson({SyntheticScene("keyed", 3, 2)}));
  const std::string second =
      WriteFile("two.json", formats::WriteDemonstrationJson({SyntheticScene("keyed", 4, 2)}));
  const CliResult stored = Cli({"upload", first, "--idempotency-key", "recording-7"});
  ASSERT_EQ(stored.code(), 0) << stored.err;
  const CliResult again = Cli({"upload", first, "--idempotency-key", "recording-7"});
  EXPECT_EQ(again.code(), 0) << again.err;
  EXPECT_EQ(again.out, "already stored as " + stored.out);  // the stored one, not a new one

  const CliResult conflict = Cli({"upload", second, "--idempotency-key", "recording-7"});
  EXPECT_EQ(conflict.code(), 4) << conflict.err;
  EXPECT_TRUE(conflict.err.starts_with("sightline: upload: ALREADY_EXISTS: ")) << conflict.err;
  EXPECT_EQ(ListDemonstrations("keyed").size(), 1u);
}

// Issue 18, item 13: a second recording that repeats a category of the
// first (the same demonstrations in another file) imported its new
// categories and then failed with ALREADY_EXISTS. Now what is stored already
// is reported as such, and an import that fails stores nothing.
TEST_F(CliEndToEnd, ImportAsrReportsWhatIsStoredAlreadyAndStoresAllOfARecordingOrNothing) {
  using formats::test_util::AsrSchema;
  using formats::test_util::TestDatabase;
  const auto write_recording = [&](const std::string& name,
                                   const std::vector<std::string>& categories) {
    const std::filesystem::path path = dir() / name;
    TestDatabase db(path);
    db.CreateTables(AsrSchema::kV2);
    for (const std::string& category : categories) {
      // Each category's poses depend on its name only, so the same
      // category in two recordings is the same demonstration.
      const double x = static_cast<double>(std::hash<std::string>{}(category) % 100) / 100;
      const long long pattern = db.AddPattern(category);
      for (int i = 0; i < 3; ++i) {
        const long long set = db.AddSet(pattern);
        v1::ObjectObservation cup = Object("Cup", "1", x + 0.01 * i, 0, 0.7);
        v1::ObjectObservation plate =
            Object(category == "bad" ? std::string(300, 'P') : std::string("Plate"), "1", x + 0.2,
                   0.1 * i, 0.7);
        db.AddObservation(AsrSchema::kV2, set, cup);
        db.AddObservation(AsrSchema::kV2, set, plate);
      }
    }
    return path.string();
  };
  const std::string first = write_recording("first.sqlite", {"gedeck", "cupboard"});
  const std::string second = write_recording("second.sqlite", {"shelf", "tray", "gedeck"});

  const CliResult imported = Cli({"import-asr", first});
  ASSERT_EQ(imported.code(), 0) << imported.err;
  const std::vector<v1::Demonstration> gedeck = ListDemonstrations("gedeck");
  ASSERT_EQ(gedeck.size(), 1u);

  const CliResult repeated = Cli({"import-asr", second});
  ASSERT_EQ(repeated.code(), 0) << repeated.err;
  EXPECT_NE(repeated.out.find("already stored as " + gedeck[0].id() + "  gedeck  3 snapshots"),
            std::string::npos)
      << repeated.out;
  EXPECT_EQ(ListDemonstrations("shelf").size(), 1u);
  EXPECT_EQ(ListDemonstrations("tray").size(), 1u);
  EXPECT_EQ(ListDemonstrations("gedeck").size(), 1u);
  EXPECT_EQ(ListDemonstrations("").size(), 4u);
  // As JSON, the stored one is listed in the file's order.
  const json again = CliJson({"import-asr", second});
  ASSERT_EQ(again["demonstrations"].size(), 3u);
  EXPECT_EQ(again["demonstrations"][2]["id"], gedeck[0].id());

  // The server refuses the third category (a type longer than 256
  // characters): the two stored before it are removed again.
  const std::string bad = write_recording("bad.sqlite", {"stool", "bench", "bad"});
  const CliResult refused = Cli({"import-asr", bad});
  EXPECT_EQ(refused.code(), 4) << refused.err;
  EXPECT_NE(refused.err.find("INVALID_ARGUMENT"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find(".type"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("nothing uploaded (removed the 2 demonstrations"), std::string::npos)
      << refused.err;
  EXPECT_TRUE(ListDemonstrations("stool").empty());
  EXPECT_TRUE(ListDemonstrations("bench").empty());
  EXPECT_EQ(ListDemonstrations("").size(), 4u);
}

TEST_F(CliEndToEnd, DeleteModelAndDeleteDemoTakeEffectForTheNextCommandAtOnce) {
  const json uploaded = CliJson({"upload", breakfast_file_});
  LearnWithCli("breakfast_setting");
  LearnWithCli("breakfast_setting", {"--topology", "complete"});
  const std::string query = ExampleQueryPath("breakfast_complete");
  EXPECT_EQ(CliJson({"recognize", query})["instances"][0]["modelVersion"], "2");

  // Deleting the newest version: recognition falls back to version 1 at once
  // (no waiting for the model cache to refresh).
  const CliResult one = Cli({"delete-model", "breakfast_setting", "--version", "2"});
  ASSERT_EQ(one.code(), 0) << one.err;
  EXPECT_EQ(one.out, "deleted breakfast_setting: 1 version\n");
  EXPECT_EQ(CliJson({"recognize", query})["instances"][0]["modelVersion"], "1");

  const CliResult all = Cli({"delete-model", "breakfast_setting"});
  ASSERT_EQ(all.code(), 0) << all.err;
  EXPECT_EQ(all.out, "deleted breakfast_setting: 1 version\n");
  const CliResult gone = Cli({"recognize", query, "--category", "breakfast_setting"});
  EXPECT_EQ(gone.code(), 3) << gone.out << gone.err;
  EXPECT_EQ(Cli({"recognize", query}).out, "no scene recognized\n");
  EXPECT_EQ(Cli({"models"}).code(), 0);
  EXPECT_EQ(Cli({"model", "breakfast_setting"}).code(), 3);

  const std::string demo_id = uploaded["demonstrations"][0]["id"];
  const CliResult deleted = Cli({"delete-demo", demo_id});
  ASSERT_EQ(deleted.code(), 0) << deleted.err;
  EXPECT_EQ(deleted.out, "deleted " + demo_id + "\n");
  EXPECT_EQ(Cli({"demo", demo_id}).code(), 3);
  EXPECT_EQ(Cli({"delete-demo", demo_id}).code(), 3);
  EXPECT_EQ(ListDemonstrations().size(), 1u);
  // Without its demonstrations the category cannot be learned any more.
  EXPECT_EQ(Cli({"learn", "breakfast_setting"}).code(), 4);
}

TEST_F(CliEndToEnd, LearnOfAJobCancelledWhileItRunsExitsSix) {
  const auto file = dir() / "slow.json";
  std::ofstream(file, std::ios::binary)
      << formats::WriteDemonstrationJson({SyntheticScene("slow_category", 5000, 20)});
  ASSERT_EQ(Cli({"upload", file.string()}).code(), 0);

  const auto out = dir() / "learn.out", err = dir() / "learn.err";
  ChildProcess learn(
      {CliProgram(), "--server", server().address(), "--timeout", "120", "learn", "slow_category"},
      out, err);
  // The CLI draws one progress line per change on a non-terminal stderr.
  ASSERT_TRUE(PollUntil([&] { return ReadFileText(err).find("learning") != std::string::npos; },
                        kJobTimeout, std::chrono::milliseconds(5)))
      << ReadFileText(err);
  grpc::ClientContext context;
  SetDeadline(context);
  v1::ListJobsRequest list;
  list.set_category("slow_category");
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(models().ListJobs(&context, list, &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 1);
  grpc::ClientContext cancel_context;
  SetDeadline(cancel_context);
  v1::CancelJobRequest cancel;
  cancel.set_id(jobs.jobs(0).id());
  v1::Job cancelled;
  ASSERT_TRUE(models().CancelJob(&cancel_context, cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::JOB_STATE_CANCELLED);

  const auto status = learn.Wait(kJobTimeout);
  ASSERT_TRUE(status.has_value()) << "the CLI did not notice the cancellation";
  EXPECT_EQ(*status, ExitStatus::Code(6)) << Describe(*status) << ReadFileText(err);
  EXPECT_NE(
      ReadFileText(err).find("sightline: learn: CANCELLED: job " + cancel.id() + " cancelled"),
      std::string::npos)
      << ReadFileText(err);
  // The worker's learning stops without writing a model, and the job stays cancelled.
  EXPECT_TRUE(server().WaitForLog({"\"event\":\"job.stopped\"", cancel.id()}, kJobTimeout))
      << server().LogText();
  EXPECT_EQ(GetJob(cancel.id()).state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(Cli({"model", "slow_category"}).code(), 3);
}

}  // namespace
}  // namespace sightline::integration
