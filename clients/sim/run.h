#pragma once
// sightline-sim's command line (docs/sim.md): parse, load the world, run one
// episode against the server, print and write the results.

#include <iosfwd>

namespace sightline::sim {

// Returns the exit code: 0 when the episode ran (complete or not), 1 on an
// error (bad world, failed RPC), 2 on bad arguments (CLI11's codes otherwise).
int RunSim(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace sightline::sim
