#include "clients/sim/strategy_direct.h"

#include "clients/sim/direct_plan.h"

namespace sightline::sim {

EpisodeResult RunDirect(Episode& episode, ServerClient& client, const SearchGoal& goal,
                        const StrategyOptions& options) {
  EpisodeResult result;
  result.direct_search = true;
  DirectPlan plan(episode.world().env, goal);
  Judgement judgement;
  while (true) {
    if (static_cast<int>(episode.views().size()) >= options.max_views) {
      result.stop_reason = "view budget used up";
      break;
    }
    const v1::NextBestViewResponse next = plan.Next(client, episode.robot());
    if (!next.found()) {
      result.stop_reason = "every reachable place seen (" + next.reason() + ")";
      break;
    }
    ViewRecord& record = episode.TakeView(next.view().robot(), goal.types, "direct");
    record.planned = PlannedBy{next.rating(), next.covered_poses()};
    // A view the base cannot reach is ruled out as planned, or it would be
    // proposed again.
    plan.Cover(record.reachable ? record.T_world_camera : ToIsometry(next.view().camera_pose()),
               record.index);
    if (JudgeView(episode, record, client, goal, judgement, result)) break;
  }
  result.best = judgement.best;
  result.complete_categories = judgement.complete;
  result.hypotheses = plan.hypotheses();
  return result;
}

}  // namespace sightline::sim
