// sightline-sim: the reference robot client (docs/sim.md).
#include <iostream>

#include "clients/sim/run.h"

int main(int argc, char** argv) { return sightline::sim::RunSim(argc, argv, std::cout, std::cerr); }
