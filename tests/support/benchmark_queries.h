#pragma once
// The queries the original implementation was timed on
// (../shared/data/benchmarks/queries_*.csv, README there), for the
// side-by-side benchmark and the tests that hold ours to its answers.

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/scene_object.h"

namespace sightline::testing {

struct BenchmarkQuery {
  int id = 0;
  std::string pattern;  // the category the query was made from
  std::string variant;
  int base_set_id = 0;
  std::vector<core::ObjectObservation> objects;
};

inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// Rows of a CSV file as maps from header name to field.
inline std::vector<std::map<std::string, std::string>> ReadCsv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsvLine(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    if (fields.size() != header.size()) {
      throw std::runtime_error(file.string() + ": row " + std::to_string(rows.size() + 1) +
                               " has " + std::to_string(fields.size()) + " fields, header " +
                               std::to_string(header.size()));
    }
    auto& row = rows.emplace_back();
    for (size_t i = 0; i < header.size(); ++i) row[header[i]] = fields[i];
  }
  return rows;
}

// queries_*.csv: one row per object, rows of a query consecutive.
inline std::vector<BenchmarkQuery> ReadQueries(const std::filesystem::path& file) {
  std::vector<BenchmarkQuery> queries;
  for (const auto& row : ReadCsv(file)) {
    const int id = std::stoi(row.at("query_id"));
    if (queries.empty() || queries.back().id != id) {
      BenchmarkQuery& query = queries.emplace_back();
      query.id = id;
      query.pattern = row.at("pattern");
      query.variant = row.at("variant");
      query.base_set_id = std::stoi(row.at("base_set_id"));
    }
    core::ObjectObservation object;
    object.type = row.at("type");
    object.id = row.at("observedId");
    const Eigen::Vector3d position(std::stod(row.at("px")), std::stod(row.at("py")),
                                   std::stod(row.at("pz")));
    const Eigen::Quaterniond orientation(std::stod(row.at("qw")), std::stod(row.at("qx")),
                                         std::stod(row.at("qy")), std::stod(row.at("qz")));
    object.pose = core::MakePose(position, orientation);
    queries.back().objects.push_back(std::move(object));
  }
  return queries;
}

}  // namespace sightline::testing
