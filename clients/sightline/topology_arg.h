#pragma once
// The `learn --topology` argument: a strategy name or an explicit list of
// object pairs.

#include <string>
#include <string_view>

#include "sightline/v1/model.pb.h"

namespace sightline::cli {

// Fills request->strategy (and request->relations for a pair list) from
// `star`, `complete`, `heuristic`, `optimized`, or PAIRS: a comma-separated
// list of `TYPE[#ID]:TYPE[#ID]`, e.g. "Cup#1:Plate#1,Plate#1:Knife#1". An
// omitted id is "" (any id). Throws CommandError (exit code 2) naming the
// offending pair for an empty item, a missing or repeated ':' or '#', an empty
// type or id, a pair of an object with itself, or a pair given twice (in
// either order).
void ApplyTopologyArgument(std::string_view argument, v1::LearnRequest* request);

// "Cup#1", or "Cup" when the id is empty: the notation PAIRS uses.
std::string ObjectRefText(const v1::ObjectRef& ref);

}  // namespace sightline::cli
