// Side by side with the original implementation (asr_lib_ism) on the exact
// queries it was run on (../shared/data/benchmarks, README there):
//   story_1 queries: all four story_1 models at once, as the peer's
//                    story1_heuristic, which answers for all of them every time;
//   gedeck queries:  the gedeck model alone, against the peer's heuristic tree
//                    and its hill-climbing topology.
// For each of our topologies (star, complete, and the default learning's
// optimized choice, which is what users get) it prints one markdown table per
// peer result file, by variant: mean confidence of the query's own category,
// how often ours is at least theirs, median time per query, theirs/ours.
// Ours runs single-threaded, median of --runs runs per query; theirs used
// two cores.
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "core/learner.h"
#include "core/scene_recognizer.h"
#include "tests/support/benchmark_queries.h"

namespace sightline::bench {
namespace {

using Query = testing::BenchmarkQuery;
using testing::ReadCsv;
using testing::ReadQueries;

// Confidences this close count as equal. The peer's CSV prints six
// significant digits (8/9 as 0.888889), so a tighter tolerance would count
// exact ties as losses.
constexpr double kTie = 1e-6;
const std::vector<std::string> kVariants = {"clean", "noise_small", "noise_large", "drop1",
                                            "drop_half"};

// One query's answer; the peer's comes from its CSV, ours from running.
struct Answer {
  double own = 0.0;           // best confidence of the query's own category
  double own_coverage = 0.0;  // ours only: its objects found / objects of the category
  std::string best_other;
  double other = 0.0;  // best confidence of any other category
  int n_results = 0;
  double ms = 0.0;               // median recognition time: theirs wall clock, ours thread CPU time
  double wall_ms = 0.0;          // ours only: median wall-clock time
  std::vector<double> model_ms;  // ours only: median CPU time of each model
};

// CPU time of the calling thread. On a machine shared with other jobs this
// is what our single-threaded recognition costs; wall time adds whatever
// the scheduler gave to others meanwhile.
double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return 1e3 * static_cast<double>(now.tv_sec) + 1e-6 * static_cast<double>(now.tv_nsec);
}

// peer_results_*.csv by query id.
std::map<int, Answer> ReadPeer(const std::filesystem::path& file) {
  std::map<int, Answer> answers;
  for (const auto& row : ReadCsv(file)) {
    Answer& answer = answers[std::stoi(row.at("query_id"))];
    answer.own = std::stod(row.at("confidence_own"));
    answer.best_other = row.at("best_other_pattern");
    answer.other = std::stod(row.at("confidence_best_other"));
    answer.n_results = std::stoi(row.at("n_results"));
    answer.ms = std::stod(row.at("rec_ms_median"));
  }
  return answers;
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return values.empty() ? std::nan("") : sum / static_cast<double>(values.size());
}

struct Model {
  std::string category;
  std::unique_ptr<core::SceneRecognizer> recognizer;
};

// All models on one query, `runs` times; the answer of the first run (they
// are deterministic) and the median time.
Answer RunQuery(const std::vector<Model>& models, const Query& query, int runs) {
  Answer answer;
  std::vector<double> cpu_ms;
  std::vector<double> wall_ms;
  std::vector<std::vector<double>> model_ms(models.size());
  std::vector<std::vector<core::SceneInstance>> instances(models.size());
  for (int run = 0; run < runs; ++run) {
    const auto wall_start = std::chrono::steady_clock::now();
    const double start = ThreadCpuMs();
    double previous = start;
    for (size_t m = 0; m < models.size(); ++m) {
      instances[m] = models[m].recognizer->Recognize(query.objects);
      const double now = ThreadCpuMs();
      model_ms[m].push_back(now - previous);
      previous = now;
    }
    cpu_ms.push_back(previous - start);
    wall_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start)
            .count());
  }
  for (const auto& times : model_ms) answer.model_ms.push_back(Median(times));
  for (size_t m = 0; m < models.size(); ++m) {
    answer.n_results += static_cast<int>(instances[m].size());
    if (instances[m].empty()) continue;
    const double confidence = instances[m].front().confidence;
    if (models[m].category == query.pattern) {
      answer.own = confidence;
      answer.own_coverage = instances[m].front().coverage;
    } else if (answer.best_other.empty() || confidence > answer.other) {
      answer.best_other = models[m].category;
      answer.other = confidence;
    }
  }
  answer.ms = Median(cpu_ms);
  answer.wall_ms = Median(wall_ms);
  return answer;
}

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

// Times with three significant digits: 0.0412, 0.412, 4.12, 41.2, 412.
std::string Ms(double ms) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3g", ms);
  return buffer;
}

struct Row {
  const Query* query;
  const Answer* ours;
  const Answer* theirs;
};

void PrintTable(const std::string& title, const std::vector<Row>& rows) {
  std::printf("\n#### %s\n\n", title.c_str());
  std::printf(
      "| variant | queries | conf. own ours | conf. own theirs | ours ≥ theirs | coverage own ours "
      "| best other "
      "ours | best other theirs | median ms ours (CPU) | median ms ours (wall) | median ms theirs "
      "| theirs/ours "
      "(CPU) |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<std::string> groups = kVariants;
  groups.emplace_back("all");
  for (const std::string& variant : groups) {
    std::vector<double> own_ours, own_theirs, coverage_ours, other_ours, other_theirs, ms_ours,
        wall_ours, ms_theirs;
    int at_least = 0;
    for (const Row& row : rows) {
      if (variant != "all" && row.query->variant != variant) continue;
      own_ours.push_back(row.ours->own);
      own_theirs.push_back(row.theirs->own);
      coverage_ours.push_back(row.ours->own_coverage);
      other_ours.push_back(row.ours->other);
      other_theirs.push_back(row.theirs->other);
      ms_ours.push_back(row.ours->ms);
      wall_ours.push_back(row.ours->wall_ms);
      ms_theirs.push_back(row.theirs->ms);
      at_least += row.ours->own >= row.theirs->own - kTie;
    }
    if (own_ours.empty()) continue;
    const double median_ours = Median(ms_ours);
    const double median_theirs = Median(ms_theirs);
    const double ratio = median_theirs / median_ours;
    std::printf("| %s | %zu | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s× |\n",
                variant.c_str(), own_ours.size(), Fixed(Mean(own_ours), 3).c_str(),
                Fixed(Mean(own_theirs), 3).c_str(),
                (Fixed(100.0 * at_least / static_cast<double>(own_ours.size()), 1) + " %").c_str(),
                Fixed(Mean(coverage_ours), 3).c_str(), Fixed(Mean(other_ours), 3).c_str(),
                Fixed(Mean(other_theirs), 3).c_str(), Ms(median_ours).c_str(),
                Ms(Median(wall_ours)).c_str(), Ms(median_theirs).c_str(),
                Fixed(ratio, ratio < 10.0 ? 2 : 0).c_str());
  }

  // Where ours falls short: counts per pattern and variant, then the worst.
  std::vector<Row> below;
  for (const Row& row : rows) {
    if (row.ours->own < row.theirs->own - kTie) below.push_back(row);
  }
  if (below.empty()) {
    std::printf("\nOurs is at least theirs on every query.\n");
    return;
  }
  std::map<std::string, int> by_group;
  for (const Row& row : below) ++by_group[row.query->pattern + "/" + row.query->variant];
  std::printf("\nBelow theirs on %zu queries:", below.size());
  for (const auto& [group, count] : by_group) std::printf(" %s %d;", group.c_str(), count);
  std::printf(
      "\n\n| query | pattern | variant | base set | objects | ours | coverage ours | theirs |\n"
      "|---:|---|---|---:|---:|---:|---:|---:|\n");
  std::stable_sort(below.begin(), below.end(), [](const Row& a, const Row& b) {
    return a.theirs->own - a.ours->own > b.theirs->own - b.ours->own;
  });
  for (size_t i = 0; i < std::min<size_t>(below.size(), 8); ++i) {
    const Row& row = below[i];
    std::printf("| %d | %s | %s | %d | %zu | %s | %s | %s |\n", row.query->id,
                row.query->pattern.c_str(), row.query->variant.c_str(), row.query->base_set_id,
                row.query->objects.size(), Fixed(row.ours->own, 3).c_str(),
                Fixed(row.ours->own_coverage, 3).c_str(), Fixed(row.theirs->own, 3).c_str());
  }
}

constexpr const char* kCsvColumns =
    "query_id,pattern,variant,base_set_id,n_objects,ours_conf_own,theirs_conf_own,ours_coverage_"
    "own,"
    "ours_best_other,ours_conf_best_other,theirs_best_other,theirs_conf_best_other,ours_n_results,"
    "theirs_n_results,ours_cpu_ms,ours_wall_ms,theirs_ms";

// One line per row: `prefix` (the leading columns), then kCsvColumns.
void WriteCsvRows(std::ostream& out, const std::string& prefix, const std::vector<Row>& rows) {
  for (const Row& row : rows) {
    const Query& q = *row.query;
    const Answer& ours = *row.ours;
    const Answer& theirs = *row.theirs;
    out << prefix << ',' << q.id << ',' << q.pattern << ',' << q.variant << ',' << q.base_set_id
        << ',' << q.objects.size() << ',' << ours.own << ',' << theirs.own << ','
        << ours.own_coverage << ',' << ours.best_other << ',' << ours.other << ','
        << theirs.best_other << ',' << theirs.other << ',' << ours.n_results << ','
        << theirs.n_results << ',' << ours.ms << ',' << ours.wall_ms << ',' << theirs.ms << '\n';
  }
}

struct QuerySet {
  std::string name;
  std::string queries_file;
  std::string demonstrations_file;
  std::vector<std::string> categories;  // our models
  std::vector<std::string> peers;       // peer_results_<peer>.csv
  std::string peer_training;            // what the peer reported for training
};

int Run(int argc, char** argv) {
  CLI::App app{"peer_comparison: our recognition vs the original's on ../shared/data/benchmarks"};
  std::string csv_path;
  std::vector<std::string> topologies = {"star", "complete", "default"};
  int runs = 3;
  app.add_option("--csv", csv_path,
                 "write every query's answers, ours and theirs, to this CSV file");
  app.add_option("--topology", topologies,
                 "star, complete, default (what `sightline learn` chooses, with its default "
                 "options); repeatable")
      ->check(CLI::IsMember({"star", "complete", "default"}));
  app.add_option("--runs", runs, "recognition runs per query; the median counts")
      ->check(CLI::Range(1, 100));
  // Learning minimizes a count of the recognizer's steps, so a change to the
  // recognizer also changes the default trees; comparing two builds on the
  // same trees needs them fixed.
  std::string save_trees;
  std::string load_trees;
  app.add_option("--save-default-trees", save_trees,
                 "write the default-learned relations of every model to this file");
  app.add_option("--default-trees", load_trees,
                 "learn `default` models with the relations of this file (from "
                 "--save-default-trees) instead of searching");
  CLI11_PARSE(app, argc, argv);

  const auto data_dir = FindDataOrExplain("peer_comparison");
  if (!data_dir) return 0;
  const std::filesystem::path benchmarks = *data_dir / "benchmarks";

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) throw std::runtime_error("cannot write " + csv_path);
    csv << "query_set,topology,peer," << kCsvColumns << '\n';
    csv.precision(9);
  }

  std::printf(
      "Confidence: best instance of the query's own category (0 if none), mean over the queries; "
      "\"ours ≥ theirs\": share of queries where ours ≥ theirs − %g; coverage: objects our "
      "instance "
      "found / objects of the category; best other: best confidence of any other category. Times: "
      "median over the queries of each query's median of runs (ours: %d runs, one thread, every "
      "model of the set, thread CPU time and wall time; theirs: 3 runs, two cores, wall time).\n",
      kTie, runs);

  std::ofstream trees_out;
  std::set<std::string> saved_trees;  // gedeck is learned for both query sets
  if (!save_trees.empty()) {
    trees_out.open(save_trees);
    if (!trees_out) throw std::runtime_error("cannot write " + save_trees);
  }
  std::map<std::string, std::vector<std::pair<core::ObjectKey, core::ObjectKey>>> fixed_trees;
  if (!load_trees.empty()) {
    std::ifstream in(load_trees);
    if (!in) throw std::runtime_error("cannot read " + load_trees);
    std::string category;
    core::ObjectKey a;
    core::ObjectKey b;
    while (std::getline(in, category, '\t') && std::getline(in, a.type, '\t') &&
           std::getline(in, a.id, '\t') && std::getline(in, b.type, '\t') &&
           std::getline(in, b.id)) {
      fixed_trees[category].push_back({a, b});
    }
  }

  const std::vector<QuerySet> sets = {
      {"story_1",
       "queries_story1.csv",
       "story_1.json",
       Story1Categories(),
       {"story1_heuristic"},
       "story_1 heuristic 1.4 s"},
      {"gedeck",
       "queries_gedeck.csv",
       "story_1.json",
       {"gedeck"},
       {"gedeck_heuristic", "gedeck_hillclimbing"},
       "gedeck heuristic 0.25 s, hill-climbing selection 89.6 s"},
  };
  std::vector<core::TopologyStrategy> strategies;
  for (const std::string& topology : topologies) {
    strategies.push_back(topology == "star"       ? core::TopologyStrategy::kStar
                         : topology == "complete" ? core::TopologyStrategy::kComplete
                                                  : core::TopologyStrategy::kOptimized);
  }

  for (const QuerySet& set : sets) {
    const std::vector<Query> queries = ReadQueries(benchmarks / set.queries_file);
    std::map<std::string, std::map<int, Answer>> peers;
    for (const std::string& peer : set.peers) {
      peers[peer] = ReadPeer(benchmarks / ("peer_results_" + peer + ".csv"));
      for (const Query& query : queries) {
        if (peers[peer].count(query.id) == 0) {
          throw std::runtime_error("peer_results_" + peer + ".csv has no query " +
                                   std::to_string(query.id));
        }
      }
    }
    const std::vector<Category> categories =
        LoadCategories(*data_dir, set.demonstrations_file, set.categories);

    for (core::TopologyStrategy strategy : strategies) {
      std::vector<Model> models;
      const auto learn_start = std::chrono::steady_clock::now();
      const bool optimized = strategy == core::TopologyStrategy::kOptimized;
      for (const Category& category : categories) {
        core::LearnOptions options = LearnOptionsFor(category, strategy);
        if (optimized && !load_trees.empty()) {
          options.strategy = core::TopologyStrategy::kExplicit;
          options.relations = fixed_trees.at(category.name);
        }
        core::LearnResult learned = core::Learn(category.name, category.snapshots, options);
        if (!learned.ok()) {
          throw std::runtime_error("learning " + category.name + " failed: " +
                                   learned.error().field + ": " + learned.error().message);
        }
        if (optimized && trees_out.is_open() && saved_trees.insert(category.name).second) {
          const core::SceneModel& model = learned.model();
          for (const core::Relation& r : model.topology.relations()) {
            trees_out << category.name << '\t' << model.objects[r.a].type << '\t'
                      << model.objects[r.a].id << '\t' << model.objects[r.b].type << '\t'
                      << model.objects[r.b].id << '\n';
          }
        }
        models.push_back(
            {category.name, std::make_unique<core::SceneRecognizer>(std::move(learned.model()))});
      }
      const double learn_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - learn_start).count();

      std::vector<Answer> ours;
      ours.reserve(queries.size());
      for (const Query& query : queries) ours.push_back(RunQuery(models, query, runs));

      std::printf(
          "\n### %s queries (%zu), our %s topology, %zu model%s\n\nLearning ours: %.1f ms "
          "(peer: %s).\n",
          set.name.c_str(), queries.size(), core::ToString(strategy), models.size(),
          models.size() == 1 ? "" : "s", 1000.0 * learn_s, set.peer_training.c_str());
      if (models.size() > 1) {
        std::printf("\nOurs by model, median CPU ms per query:");
        for (size_t m = 0; m < models.size(); ++m) {
          std::vector<double> times;
          for (const Answer& answer : ours) times.push_back(answer.model_ms[m]);
          std::printf(" %s %s;", models[m].category.c_str(), Ms(Median(times)).c_str());
        }
        // Where the time goes: a model is asked about every scene's queries.
        std::printf("\n\n| model \\ queries of |");
        for (const Model& query_model : models) std::printf(" %s |", query_model.category.c_str());
        std::printf("\n|---|");
        for (size_t m = 0; m < models.size(); ++m) std::printf("---:|");
        std::printf("\n");
        for (size_t m = 0; m < models.size(); ++m) {
          std::printf("| %s |", models[m].category.c_str());
          for (const Model& query_model : models) {
            std::vector<double> times;
            for (size_t q = 0; q < queries.size(); ++q) {
              if (queries[q].pattern == query_model.category) times.push_back(ours[q].model_ms[m]);
            }
            std::printf(" %s |", Ms(Median(times)).c_str());
          }
          std::printf("\n");
        }
      }
      for (const std::string& peer : set.peers) {
        std::vector<Row> rows;
        for (size_t q = 0; q < queries.size(); ++q) {
          rows.push_back({&queries[q], &ours[q], &peers[peer].at(queries[q].id)});
        }
        PrintTable(set.name + ": ours " + core::ToString(strategy) + " vs peer " + peer, rows);
        if (csv.is_open())
          WriteCsvRows(csv, set.name + ',' + core::ToString(strategy) + ',' + peer, rows);
      }
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace sightline::bench

int main(int argc, char** argv) {
  try {
    return sightline::bench::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "peer_comparison: %s\n", e.what());
    return 1;
  }
}
