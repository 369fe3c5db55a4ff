// sightline: the command-line client of a Sightline server (docs/cli.md).

#include "clients/sightline/commands.h"

int main(int argc, char** argv) { return sightline::cli::RunSightline(argc, argv); }
