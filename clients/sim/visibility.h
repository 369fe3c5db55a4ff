#pragma once
// Which objects of a world can be seen at all: every reachable standable
// base position on a 0.1 m lattice, every 10° of heading, every 5° of tilt
// within the limits (pan 0: the base turns instead). Tells a search that
// missed an object apart from an object no robot could find.

#include <optional>
#include <vector>

#include "clients/sim/perception.h"

namespace sightline::sim {

struct ObjectVisibility {
  const WorldObject* object = nullptr;
  int views = 0;                          // sampled robot states that see it
  std::optional<v1::RobotState> example;  // the first of them
};

std::vector<ObjectVisibility> CheckVisibility(const World& world, const Perception& perception,
                                              const v1::RobotState& start);

}  // namespace sightline::sim
