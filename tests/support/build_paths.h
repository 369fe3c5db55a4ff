#pragma once
// Where this checkout and the programs built from it are, for tests and
// benchmarks. Only build_paths.cc is compiled with these paths: no other
// compile line names the checkout, so ccache shares every other compile
// between clones in different folders (CI clones afresh each time).

#include <filesystem>
#include <string>

namespace sightline::testing {

std::filesystem::path SourceDir();    // the repository root
std::filesystem::path ExamplesDir();  // <root>/examples, the bundled data

// Built programs, as absolute paths.
std::string SightlinedProgram();
std::string CliProgram();
std::string SimProgram();
std::string MakeExamplesProgram();

}  // namespace sightline::testing
