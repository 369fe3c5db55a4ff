#pragma once
// The uninformed baseline: the coverage plan's views in order, searching
// every sought type in each, until the sought scenes are complete (judged by
// Recognize), the views run out or the view budget ends.

#include "clients/sim/strategy.h"

namespace sightline::sim {

EpisodeResult RunCoverage(Episode& episode, ServerClient& client, const SearchGoal& goal,
                          const StrategyOptions& options);

}  // namespace sightline::sim
