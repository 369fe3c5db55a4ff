#pragma once
// Active scene recognition (search.md §5.1, the original's mode 3): the
// server's search session — NextView, move, look, ReportDetections — until
// the sought scenes are complete. The session (its direct search on, the default)
// plans on predictions, then on demonstrated places (unless
// --no-demonstrated-places), and when neither gives a view, with the
// uninformed direct search, until a new object brings predictions again;
// when the direct search has seen every place the robot can reach, NextView
// finds no view and the episode stops.

#include "clients/sim/strategy.h"

namespace sightline::sim {

// The StartSearch request for the episode's robot, camera and goal, with the
// objects found so far.
v1::StartSearchRequest StartRequest(const Episode& episode, const SearchGoal& goal);

EpisodeResult RunAsr(Episode& episode, ServerClient& client, const SearchGoal& goal,
                     const StrategyOptions& options);

}  // namespace sightline::sim
