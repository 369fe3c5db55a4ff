#include "clients/sightline/topology_arg.h"

#include <set>
#include <utility>
#include <vector>

#include "clients/sightline/session.h"

namespace sightline::cli {
namespace {

std::string_view Trim(std::string_view text) {
  const auto begin = text.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const auto end = text.find_last_not_of(" \t");
  return text.substr(begin, end - begin + 1);
}

std::vector<std::string_view> Split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const auto end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

CommandError PairError(std::size_t index, std::string_view pair, const std::string& problem) {
  return CommandError(kExitUsage, "INVALID_INPUT",
                      "--topology: pair " + std::to_string(index + 1) + " \"" + std::string(pair) +
                          "\": " + problem + " (expected TYPE[#ID]:TYPE[#ID])");
}

v1::ObjectRef ParseObject(std::string_view text, std::size_t index, std::string_view pair) {
  const std::vector<std::string_view> parts = Split(Trim(text), '#');
  if (parts.size() > 2) throw PairError(index, pair, "more than one '#' in an object");
  v1::ObjectRef ref;
  const std::string_view type = Trim(parts[0]);
  if (type.empty()) throw PairError(index, pair, "empty object type");
  ref.set_type(std::string(type));
  if (parts.size() == 2) {
    const std::string_view id = Trim(parts[1]);
    if (id.empty()) throw PairError(index, pair, "empty id after '#'");
    ref.set_id(std::string(id));
  }
  return ref;
}

}  // namespace

std::string ObjectRefText(const v1::ObjectRef& ref) {
  return ref.id().empty() ? ref.type() : ref.type() + "#" + ref.id();
}

void ApplyTopologyArgument(std::string_view argument, v1::LearnRequest* request) {
  static const std::pair<std::string_view, v1::TopologyStrategy> kNamed[] = {
      {"star", v1::TOPOLOGY_STRATEGY_STAR},
      {"complete", v1::TOPOLOGY_STRATEGY_COMPLETE},
      {"heuristic", v1::TOPOLOGY_STRATEGY_HEURISTIC},
      {"optimized", v1::TOPOLOGY_STRATEGY_OPTIMIZED},
  };
  const std::string_view trimmed = Trim(argument);
  for (const auto& [name, strategy] : kNamed) {
    if (trimmed == name) {
      request->set_strategy(strategy);
      request->clear_relations();
      return;
    }
  }
  if (trimmed.find(':') == std::string_view::npos) {
    throw CommandError(kExitUsage, "INVALID_INPUT",
                       "--topology: \"" + std::string(argument) +
                           "\" is neither star, complete, heuristic, optimized nor a list of "
                           "pairs TYPE[#ID]:TYPE[#ID],...");
  }

  request->set_strategy(v1::TOPOLOGY_STRATEGY_EXPLICIT);
  request->clear_relations();
  // Relations are undirected: "A:B" and "B:A" are the same pair.
  std::set<std::pair<std::string, std::string>> seen;
  const std::vector<std::string_view> pairs = Split(trimmed, ',');
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const std::string_view pair = Trim(pairs[i]);
    if (pair.empty()) throw PairError(i, pair, "empty pair");
    const std::vector<std::string_view> ends = Split(pair, ':');
    if (ends.size() != 2) {
      throw PairError(i, pair, ends.size() < 2 ? "missing ':'" : "more than one ':'");
    }
    v1::Relation relation;
    *relation.mutable_a() = ParseObject(ends[0], i, pair);
    *relation.mutable_b() = ParseObject(ends[1], i, pair);
    const std::string a = ObjectRefText(relation.a());
    const std::string b = ObjectRefText(relation.b());
    if (a == b) throw PairError(i, pair, "relates an object to itself");
    if (!seen.insert(std::minmax(a, b)).second) throw PairError(i, pair, "pair given twice");
    *request->add_relations() = std::move(relation);
  }
}

}  // namespace sightline::cli
