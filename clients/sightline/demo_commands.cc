// `demos`, `demo ID`, `delete-demo ID`.

#include <iostream>
#include <memory>

#include "clients/sightline/commands.h"
#include "clients/sightline/demonstration_listing.h"
#include "clients/sightline/print.h"
#include "sightline/v1/demonstration.grpc.pb.h"

namespace sightline::cli {
namespace {

struct DemoOptions {
  std::string category;
  std::string id;
  bool snapshots = false;
};

void ListDemonstrations(Session& session, const DemoOptions& options) {
  v1::ListDemonstrationsResponse all;
  for (auto& demonstration : ListAllDemonstrations(session, options.category)) {
    *all.add_demonstrations() = std::move(demonstration);
  }
  if (session.options.json) {
    std::cout << ToJson(all);
  } else {
    std::cout << FormatDemonstrationTable(
        {all.demonstrations().begin(), all.demonstrations().end()});
  }
}

void GetDemonstration(Session& session, const DemoOptions& options) {
  auto stub = v1::DemonstrationService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::GetDemonstrationRequest request;
  request.set_id(options.id);
  request.set_include_snapshots(options.snapshots);
  v1::Demonstration demonstration;
  if (const auto status = stub->GetDemonstration(&context, request, &demonstration); !status.ok()) {
    throw RpcError(status);
  }
  std::cout << (session.options.json ? ToJson(demonstration) : FormatDemonstration(demonstration));
}

void DeleteDemonstration(Session& session, const DemoOptions& options) {
  auto stub = v1::DemonstrationService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::DeleteDemonstrationRequest request;
  request.set_id(options.id);
  v1::DeleteDemonstrationResponse response;
  if (const auto status = stub->DeleteDemonstration(&context, request, &response); !status.ok()) {
    throw RpcError(status);
  }
  std::cout << (session.options.json ? ToJson(response) : "deleted " + options.id + "\n");
}

// Registers one subcommand whose action calls `run` with its options.
CLI::App* AddCommand(CLI::App& app, Session& session, const std::string& name,
                     const std::string& description, std::shared_ptr<DemoOptions> options,
                     void (*run)(Session&, const DemoOptions&)) {
  auto* command = app.add_subcommand(name, description);
  command->callback([&session, name, options, run] {
    session.command = name;
    session.action = [&session, options, run] { run(session, *options); };
  });
  return command;
}

}  // namespace

void AddDemonstrationCommands(CLI::App& app, Session& session) {
  auto options = std::make_shared<DemoOptions>();
  AddCommand(app, session, "demos", "List the stored demonstrations (every page)", options,
             ListDemonstrations)
      ->add_option("--category", options->category, "only this scene category");

  auto* demo =
      AddCommand(app, session, "demo", "Show one demonstration", options, GetDemonstration);
  demo->add_option("ID", options->id, "demonstration id (demo-…)")->required();
  demo->add_flag("--snapshots", options->snapshots, "also print every snapshot's objects");

  AddCommand(app, session, "delete-demo", "Delete one demonstration", options, DeleteDemonstration)
      ->add_option("ID", options->id, "demonstration id (demo-…)")
      ->required();
}

}  // namespace sightline::cli
