#pragma once
// What an episode looks for: the sought scene categories (every model on
// the server), their object types, and when the search is done — the
// server's completion rule, judged through Recognize when no search session
// does it (the coverage strategy).

#include <string>
#include <vector>

#include "clients/sim/server_client.h"

namespace sightline::sim {

struct SearchGoal {
  std::vector<std::string> categories;
  std::vector<std::string> types;  // every object type of the categories, sorted
  double min_confidence = 0.85;    // story 1 of the original
  v1::CompletionRule completion = v1::ANY_CATEGORY;
  std::string environment = "lab";
  std::uint64_t seed = 1;
  // Ask the server to look where the scenes were demonstrated (the lab's
  // recordings share the map frame) before and after its predictions.
  bool demonstrated_places = true;
};

// Every model's newest version on the server; throws std::runtime_error if
// there is none (nothing to search for).
SearchGoal GoalFromModels(const std::vector<v1::SceneModel>& models);

struct Judgement {
  std::vector<v1::SceneInstance> best;  // best instance per sought category found
  std::vector<std::string> complete;    // categories complete at min_confidence
  bool done = false;                    // the completion rule holds
};

// The rule of the search sessions (docs/api.md SearchService): a category is
// complete when its best instance has every object at min_confidence.
Judgement Judge(const SearchGoal& goal, const std::vector<v1::SceneInstance>& instances);

// Recognize on `objects` and Judge the result.
Judgement RecognizeAndJudge(ServerClient& client, const SearchGoal& goal,
                            const std::vector<v1::ObjectObservation>& objects);

}  // namespace sightline::sim
