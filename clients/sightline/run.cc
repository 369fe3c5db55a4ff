// The whole CLI run: parsing, the selected command, error reporting.

#include <CLI/CLI.hpp>
#include <iostream>

#include "clients/sightline/commands.h"
#include "clients/sightline/session.h"
#include "clients/sightline/validators.h"

namespace sightline::cli {
namespace {

constexpr const char* kFooter = R"(
Server: --server, else $SIGHTLINE_SERVER, else localhost:50051.
TLS: --ca-file ($SIGHTLINE_CA_FILE) or --tls; client certificate: --cert and
--key ($SIGHTLINE_CERT, $SIGHTLINE_KEY). Without them: plaintext.
Token: --token, else $SIGHTLINE_TOKEN (needed unless the server runs --auth off).
Exit codes:
  0  success
  1  the server answered with an error not listed below
  2  usage error, or an unreadable or malformed input file
  3  NOT_FOUND
  4  request rejected: INVALID_ARGUMENT, FAILED_PRECONDITION, ALREADY_EXISTS
  5  server unreachable: UNAVAILABLE, DEADLINE_EXCEEDED
  6  the learning job FAILED or was CANCELLED
  7  not allowed: UNAUTHENTICATED (no or a bad token), PERMISSION_DENIED
See docs/cli.md.)";

}  // namespace

int RunSightline(int argc, const char* const* argv) {
  Session session;
  CLI::App app{
      "sightline: upload demonstrations, learn scene models and recognize scenes on a "
      "Sightline server."};
  app.name("sightline");
  app.require_subcommand(1);
  app.fallthrough();  // global flags may follow the command
  app.footer(kFooter);
  app.add_option("--server", session.options.server, "server address HOST:PORT");
  app.add_flag("--json", session.options.json,
               "print the response(s) as one JSON document (protobuf JSON mapping), errors as "
               "{\"error\": {...}}");
  auto* timeout = app.add_option("--timeout", session.options.timeout_s,
                                 "deadline of each RPC in seconds (default 30); also bounds "
                                 "`learn`'s wait, which is otherwise unbounded")
                      ->check(Positive());
  clients::AddChannelSecurityOptions(app, session.options.security);
  app.get_option("--ca-file")->envname("SIGHTLINE_CA_FILE");
  app.get_option("--cert")->envname("SIGHTLINE_CERT");
  app.get_option("--key")->envname("SIGHTLINE_KEY");

  AddUploadCommands(app, session);
  AddDemonstrationCommands(app, session);
  AddModelCommands(app, session);
  AddRecognizeCommand(app, session);
  AddSearchCommands(app, session);
  AddAdminCommands(app, session);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version requests exit 0; every real parse error is a usage error.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  session.options.timeout_given = timeout->count() > 0;

  std::string code, message;
  int exit_code = kExitOk;
  bool json_printed = false;
  try {
    session.action();
    return kExitOk;
  } catch (const CommandError& e) {
    code = e.code();
    message = e.what();
    exit_code = e.exit_code();
    json_printed = e.json_printed();
  } catch (const std::exception& e) {
    code = "UNKNOWN";
    message = e.what();
    exit_code = kExitServerError;
  }
  std::cerr << "sightline: " << session.command << ": " << code << ": " << message << "\n";
  if (session.options.json && !json_printed) std::cout << ErrorJson(code, message);
  return exit_code;
}

}  // namespace sightline::cli
