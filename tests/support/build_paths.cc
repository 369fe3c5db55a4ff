#include "tests/support/build_paths.h"

namespace sightline::testing {

std::filesystem::path SourceDir() { return SIGHTLINE_SOURCE_DIR; }
std::filesystem::path ExamplesDir() { return SourceDir() / "examples"; }

std::string SightlinedProgram() { return SIGHTLINE_SIGHTLINED; }
std::string CliProgram() { return SIGHTLINE_CLI; }
std::string SimProgram() { return SIGHTLINE_SIM; }
std::string MakeExamplesProgram() { return SIGHTLINE_MAKE_EXAMPLES; }

}  // namespace sightline::testing
