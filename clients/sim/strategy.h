#pragma once
// What the search strategies share: their limits and how an episode ended.

#include <functional>
#include <string>
#include <vector>

#include "clients/sim/coverage_plan.h"
#include "clients/sim/episode.h"
#include "clients/sim/search_goal.h"
#include "clients/sim/server_client.h"

namespace sightline::sim {

struct StrategyOptions {
  int max_views = 200;
  CoverageOptions coverage;
  // asr: called with the session's id once the server started it, so that
  // someone can follow the search while it runs (docs/console.md).
  std::function<void(const std::string& session_id)> on_session;
};

struct EpisodeResult {
  bool complete = false;
  std::string stop_reason;
  std::vector<std::string> complete_categories;
  std::vector<v1::SceneInstance> best;         // best instance per sought category
  std::string session_id;                      // asr only
  std::vector<v1::PredictedPose> predictions;  // of the session's last NextView
};

// Sets the record's best scene from instances (the most confident one).
void NoteBest(ViewRecord& record, const std::vector<v1::SceneInstance>& instances);

}  // namespace sightline::sim
