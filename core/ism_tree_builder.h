#pragma once
// From a relation topology to an ISM tree (ism.md §6.2): the topology is cut
// into star-shaped clusters, the clusters are nested depth first, and every
// member of an ISM stores its demonstrated poses relative to the ISM's
// reference frame.

#include <string>
#include <vector>

#include "core/relation_topology.h"
#include "core/scene_model.h"
#include "core/tracks.h"

namespace sightline::core {

// `symmetry[i]` belongs to tracks.objects[i]. The topology must be valid and
// connected over all tracks (the learner checks this).
SceneModel BuildIsmTree(const std::string& category, const Tracks& tracks,
                        const std::vector<ObjectSymmetry>& symmetry,
                        const RelationTopology& topology, const RecognitionParameters& parameters);

}  // namespace sightline::core
