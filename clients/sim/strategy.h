#pragma once
// What the search strategies share: their limits and how an episode ended.

#include <functional>
#include <string>
#include <vector>

#include "clients/sim/coverage_plan.h"
#include "clients/sim/episode.h"
#include "clients/sim/search_goal.h"
#include "clients/sim/server_client.h"
#include "core/search/direct_search.h"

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
  // The direct search's hypotheses at the end, if it ran (direct, or asr's
  // fallback): what the picture shows and the summary's share of places seen.
  std::vector<core::DirectHypothesis> hypotheses;
  bool direct_search = false;
};

// The robot and camera as the API describes them, the camera with each of
// `types`' object radius (the largest corner distance of its bounding box:
// perception needs every corner in view).
v1::RobotModel RobotModelMessage(const Environment& env);
v1::CameraModel CameraMessage(const Environment& env, const std::vector<std::string>& types);

// Sets the record's best scene from instances (the most confident one).
void NoteBest(ViewRecord& record, const std::vector<v1::SceneInstance>& instances);

// What an uninformed strategy does after each view: recognizes again if the
// view saw something new (`judgement` keeps the last answer), notes the best
// scene, publishes the picture. True when the sought scenes are complete;
// `result` then says so.
bool JudgeView(Episode& episode, ViewRecord& record, ServerClient& client, const SearchGoal& goal,
               Judgement& judgement, EpisodeResult& result);

}  // namespace sightline::sim
