#pragma once
// What an episode prints and writes: the progress line per view, the
// summary (text and JSON) and the trace of every view (JSON).

#include <nlohmann/json.hpp>
#include <string>

#include "clients/sim/episode.h"
#include "clients/sim/search_goal.h"
#include "clients/sim/strategy.h"

namespace sightline::sim {

struct EpisodeInfo {
  std::string strategy;
  std::string world;
  int start = 0;
  std::uint64_t seed = 1;
  double server_seconds = 0;
  PerceptionOptions perception;  // the noise the episode ran with
};

// "view 3  found 5/8  best gedeck 0.88  utility 97.9  travel 1.2 m"
// (found / objects in the world; travel of this view).
std::string ProgressLine(const ViewRecord& record, int objects_present);

nlohmann::json SummaryJson(const Episode& episode, const SearchGoal& goal,
                           const EpisodeResult& result, const EpisodeInfo& info);
// The summary for people, from SummaryJson.
std::string SummaryText(const nlohmann::json& summary);

nlohmann::json TraceJson(const Episode& episode, const EpisodeResult& result,
                         const EpisodeInfo& info);

// Pieces of the trace, also read back by tests.
nlohmann::json StateJson(const v1::RobotState& state);
nlohmann::json PoseJson(const Eigen::Isometry3d& T);
Eigen::Isometry3d PoseFromJson(const nlohmann::json& pose);

}  // namespace sightline::sim
