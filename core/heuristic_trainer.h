#pragma once
// The heuristic trainer's choice of relations (ism.md §7): agglomerative
// clustering that first joins the two objects whose relative direction (and
// optionally orientation) stays most stable over the demonstration; the
// joined pair then moves as one object, at its reference's pose. The
// relations it models are those of its clusters and of the final root star;
// the tree itself is built from them like any other topology.

#include "core/interruption.h"
#include "core/relation_topology.h"
#include "core/tracks.h"

namespace sightline::core {

struct HeuristicOptions {
  double together_ratio = 0.90;      // pairs seen together in fewer snapshots are not joined
  double static_break_ratio = 0.01;  // admissible with fewer breaks than this share
  double max_angle_deg = 45.0;       // a direction change beyond this is a break
  bool check_orientation = false;    // also break on relative orientation changes
  double min_confidence = 0.7;       // 1 - breaks / common must exceed this
};

// A spanning tree over all tracks (n - 1 relations). Once `interruption`
// is, the clustering stops where it is (check it afterwards).
RelationTopology HeuristicTopology(const Tracks& tracks, const HeuristicOptions& options = {},
                                   const Interruption& interruption = {});

}  // namespace sightline::core
