#pragma once
// Active scene recognition (search.md §5.1, the original's mode 3): the
// coverage search until the first object is found, then the server's search
// session — NextView, move, look, ReportDetections — until the sought scenes
// are complete. When the server finds no view worth it, the coverage search
// continues (reporting its views to the session) until something new is
// found, and then the session guides again.

#include "clients/sim/strategy.h"

namespace sightline::sim {

// The StartSearch request for the episode's robot, camera and goal, with the
// objects found so far.
v1::StartSearchRequest StartRequest(const Episode& episode, const SearchGoal& goal);

EpisodeResult RunAsr(Episode& episode, ServerClient& client, const SearchGoal& goal,
                     const StrategyOptions& options);

}  // namespace sightline::sim
