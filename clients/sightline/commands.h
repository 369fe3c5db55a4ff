#pragma once
// Registration of the CLI's subcommands. Each adds its subcommands to `app`;
// the one the user selects sets session.command and session.action.

#include <CLI/CLI.hpp>
#include <string>

#include "clients/sightline/session.h"

namespace sightline::cli {

// Runs `sightline` with these arguments (argv[0] is the program name):
// parses them, runs the selected command, prints errors, and returns the exit
// code. Output goes to std::cout and std::cerr.
int RunSightline(int argc, const char* const* argv);

// Accepts numbers > 0; CLI11's own PositiveNumber names the largest double
// in its message.
inline CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0;
        return CLI::detail::lexical_cast(text, value) && value > 0 ? ""
                                                                   : "must be > 0, got " + text;
      },
      "> 0");
}

void AddUploadCommands(CLI::App& app, Session& session);         // upload, import-asr
void AddDemonstrationCommands(CLI::App& app, Session& session);  // demos, demo, delete-demo
void AddModelCommands(CLI::App& app, Session& session);  // learn, job, models, model, delete-model
void AddRecognizeCommand(CLI::App& app, Session& session);  // recognize

}  // namespace sightline::cli
