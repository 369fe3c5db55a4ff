#pragma once
// `model --dot`: a model as Graphviz (DOT) text for a person to look at.

#include <string>

#include "sightline/v1/model.pb.h"

namespace sightline::cli {

// One `digraph` with two clusters, so that `dot -Tsvg` draws both:
// `cluster_topology`, a node per model object and an undirected edge
// (dir=none) per relation of model.topology; and `cluster_tree`, a node per
// ISM (name, reference object, leaf count) with an edge to each member: to
// the child ISM's node for a sub-scene, to a node of its own for a leaf
// object. Labels are quoted and escaped; a bad index or a relation naming
// no model object is drawn dashed rather than dropped.
std::string FormatModelDot(const v1::SceneModel& model);

}  // namespace sightline::cli
