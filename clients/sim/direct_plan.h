#pragma once
// The robot's side of the uninformed direct search (core/search/direct_search.h):
// hypotheses wherever an object of the sought scenes may stand — on the
// furniture boxes' tops, or over the map's occupied cells when the
// environment has no furniture but walls — each next view planned on the
// uncovered ones by the server's NextBestView (the same rating its
// sessions use), and every view taken covering what it saw.

#include <string>
#include <vector>

#include "clients/sim/episode.h"
#include "clients/sim/search_goal.h"
#include "clients/sim/server_client.h"
#include "core/next_best_view/camera_model.h"
#include "core/search/direct_search.h"

namespace sightline::sim {

class DirectPlan {
 public:
  DirectPlan(const Environment& env, const SearchGoal& goal,
             core::DirectSearchOptions options = {});

  // The server's next-best view on the uncovered hypotheses from `robot`;
  // found false (with the reason) when none is worth a view: every
  // hypothesis the robot can reach is covered.
  v1::NextBestViewResponse Next(ServerClient& client, const v1::RobotState& robot) const;

  // Covers what a camera at T_world_camera saw; `view` is its 1-based index.
  int Cover(const Eigen::Isometry3d& T_world_camera, int view);
  // Covers what the views of `episode` saw that are not covered yet.
  void CoverViews(const Episode& episode);

  const std::vector<core::DirectHypothesis>& hypotheses() const { return hypotheses_; }
  core::DirectSearchProgress Progress() const { return core::Progress(hypotheses_); }

 private:
  const Environment& env_;
  std::string environment_;
  core::DirectSearchOptions options_;
  core::CameraModel camera_;  // the request's camera, as the server reads it
  double radius_ = 0;         // of kDirectSearchType in camera_
  std::vector<core::DirectHypothesis> hypotheses_;
  int covered_views_ = 0;  // views of the episode covered so far
};

}  // namespace sightline::sim
