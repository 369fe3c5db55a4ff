#pragma once
// The input of `recognize`: which objects a file gives.

#include <string>
#include <vector>

#include "sightline/v1/types.pb.h"

namespace sightline::cli {

// The objects of a query file {"objects": [...]}, or of the first snapshot of
// the first scene of a demonstration file. Throws CommandError (exit 2)
// naming `path` and the JSON path of the problem.
std::vector<v1::ObjectObservation> ParseRecognizeInput(const std::string& path,
                                                       const std::string& text);

}  // namespace sightline::cli
