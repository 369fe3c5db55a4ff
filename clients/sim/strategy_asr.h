#pragma once
// Active scene recognition (search.md §5.1, the original's mode 3): the
// server's search session — NextView, move, look, ReportDetections — until
// the sought scenes are complete (with --no-demonstrated-places, the direct
// search first until an object is found). When the server finds no view
// worth it, the direct search (DirectPlan) continues, reporting its views
// to the session, until something new is found, and then the session
// guides again; when the direct search has seen every place it can reach,
// the episode stops.

#include "clients/sim/strategy.h"

namespace sightline::sim {

// The StartSearch request for the episode's robot, camera and goal, with the
// objects found so far.
v1::StartSearchRequest StartRequest(const Episode& episode, const SearchGoal& goal);

EpisodeResult RunAsr(Episode& episode, ServerClient& client, const SearchGoal& goal,
                     const StrategyOptions& options);

}  // namespace sightline::sim
