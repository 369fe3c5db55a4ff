#pragma once
// The competent uninformed baseline: the direct search alone (DirectPlan),
// searching every sought type in each view, until the sought scenes are
// complete (judged by Recognize), no view on the uncovered hypotheses is
// worth it (every place it can reach is seen), or the view budget ends.

#include "clients/sim/strategy.h"

namespace sightline::sim {

EpisodeResult RunDirect(Episode& episode, ServerClient& client, const SearchGoal& goal,
                        const StrategyOptions& options);

}  // namespace sightline::sim
