#include "clients/sim/strategy_coverage.h"

namespace sightline::sim {

EpisodeResult RunCoverage(Episode& episode, ServerClient& client, const SearchGoal& goal,
                          const StrategyOptions& options) {
  EpisodeResult result;
  CoveragePlan plan(*episode.world().env.grid, episode.robot(), options.coverage);
  Judgement judgement;
  while (true) {
    if (static_cast<int>(episode.views().size()) >= options.max_views) {
      result.stop_reason = "view budget used up";
      break;
    }
    const auto target = plan.Next(episode.robot());
    if (!target) {
      result.stop_reason = "nowhere left to search";
      break;
    }
    ViewRecord& record = episode.TakeView(*target, goal.types, "coverage");
    if (JudgeView(episode, record, client, goal, judgement, result)) break;
  }
  result.best = judgement.best;
  result.complete_categories = judgement.complete;
  return result;
}

}  // namespace sightline::sim
