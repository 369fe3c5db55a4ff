#pragma once
// Registration of the CLI's subcommands. Each adds its subcommands to `app`;
// the one the user selects sets session.command and session.action.

#include <CLI/CLI.hpp>

#include "clients/sightline/session.h"

namespace sightline::cli {

// Runs `sightline` with these arguments (argv[0] is the program name):
// parses them, runs the selected command, prints errors, and returns the exit
// code. Output goes to std::cout and std::cerr.
int RunSightline(int argc, const char* const* argv);

void AddUploadCommands(CLI::App& app, Session& session);         // upload, import-asr
void AddDemonstrationCommands(CLI::App& app, Session& session);  // demos, demo, delete-demo
void AddModelCommands(CLI::App& app, Session& session);  // learn, job, models, model, delete-model
void AddRecognizeCommand(CLI::App& app, Session& session);  // recognize
// put-env, envs, delete-env, predict, nbv
void AddSearchCommands(CLI::App& app, Session& session);
void AddAdminCommands(CLI::App& app, Session& session);    // admin migrate|export|import|token
void AddTokenCommands(CLI::App& admin, Session& session);  // admin token create|list|revoke

}  // namespace sightline::cli
