#pragma once
// Every page of ListDemonstrations, for `demos` and for the uploads that
// look first at what is stored.

#include <string>
#include <vector>

#include "sightline/v1/demonstration.pb.h"

namespace sightline::cli {

class Session;

// The namespace's demonstrations (of `category`, or all if empty), without
// snapshots, oldest first; throws the RPC's error.
std::vector<v1::Demonstration> ListAllDemonstrations(Session& session, const std::string& category);

}  // namespace sightline::cli
