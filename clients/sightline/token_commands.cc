// sightline admin token create | list | revoke. With --store (or
// SIGHTLINE_STORE) they work on the store itself, which is how the first
// admin token of a new deployment is made; otherwise they call the server's
// AdminService with an admin --token.

#include <grpcpp/grpcpp.h>

#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>

#include "auth/access_policy.h"
#include "auth/token_secret.h"
#include "clients/sightline/commands.h"
#include "clients/sightline/noise_arguments.h"
#include "clients/sightline/print.h"
#include "requests/grpc_status.h"
#include "requests/validation.h"
#include "sightline/v1/admin.grpc.pb.h"
#include "storage/model_store.h"

namespace sightline::cli {
namespace {

struct TokenOptions {
  std::string store;  // --store, else SIGHTLINE_STORE; empty: through the server
  std::string role;
  std::string space;
  bool all_namespaces = false;  // --all-namespaces: space becomes auth::kAllNamespaces
  std::string description;
  NoiseArguments noise;
  std::string id;
};

const std::map<std::string, v1::Role> kRoles = {
    {"robot", v1::ROLE_ROBOT}, {"trainer", v1::ROLE_TRAINER}, {"admin", v1::ROLE_ADMIN}};

std::string StoreUrl(const TokenOptions& options) {
  if (!options.store.empty()) return options.store;
  const char* env = std::getenv("SIGHTLINE_STORE");
  return env != nullptr ? env : "";
}

std::unique_ptr<storage::ModelStore> OpenStore(const std::string& url) {
  auto store = storage::OpenModelStore(url);
  if (!store.ok()) throw RpcError(requests::ToGrpc(store.status()));
  return std::move(*store);
}

template <typename T>
T OrThrow(storage::StatusOr<T> result) {
  if (!result.ok()) throw RpcError(requests::ToGrpc(result.status()));
  return std::move(*result);
}

std::string Describe(const v1::Token& token) {
  std::string line = token.id() + "  " + std::string(auth::RoleName(token.role())) + "  " +
                     token.namespace_() + (token.revoked() ? "  revoked" : "");
  if (const std::string noise = FormatDetectorNoise(token.detector_noise()); !noise.empty())
    line += "  noise " + noise;
  if (!token.description().empty()) line += "  " + token.description();
  return line + "\n";
}

void Create(Session& session, const TokenOptions& options) {
  v1::CreateTokenRequest request;
  request.set_role(kRoles.at(options.role));
  request.set_namespace_(options.all_namespaces ? std::string(auth::kAllNamespaces)
                                                : options.space);
  request.set_description(options.description);
  if (auto noise = DeclaredNoise(options.noise)) *request.mutable_detector_noise() = *noise;
  v1::CreateTokenResponse response;
  const std::string url = StoreUrl(options);
  if (!options.all_namespaces && options.space.empty()) {
    throw CommandError(kExitUsage, "INVALID_ARGUMENT",
                       "--namespace: required (or --all-namespaces)");
  }
  if (options.all_namespaces && (options.role != "admin" || url.empty())) {
    throw CommandError(kExitUsage, "INVALID_ARGUMENT",
                       "--all-namespaces: makes an admin token on the store only (--role admin "
                       "--store URL)");
  }
  if (!url.empty()) {
    if (auto s = requests::ValidateCreateToken(request, requests::Limits{}); !s.ok()) {
      throw CommandError(kExitUsage, "INVALID_ARGUMENT", "--" + s.error_message());
    }
    const std::optional<auth::IssuedSecret> issued = auth::IssueSecret();
    if (!issued.has_value()) throw CommandError(kExitServerError, "INTERNAL", "no randomness");
    *response.mutable_token() =
        OrThrow(OpenStore(url)->PutToken(auth::StoredTokenOf(*issued, request)));
    response.set_secret(issued->secret);
  } else {
    grpc::ClientContext context;
    session.SetDeadline(context);
    auto stub = v1::AdminService::NewStub(session.Channel());
    if (const auto status = stub->CreateToken(&context, request, &response); !status.ok())
      throw RpcError(status);
  }
  if (session.options.json) {
    std::cout << ToJson(response);
    return;
  }
  // The secret alone on stdout, so that SIGHTLINE_TOKEN=$(sightline admin
  // token create ...) works; what it is goes to stderr.
  std::cout << response.secret() << "\n";
  std::cerr << "created token " << Describe(response.token())
            << "(its secret, above, is shown this once: the store keeps only a hash)\n";
}

void List(Session& session, const TokenOptions& options) {
  v1::ListTokensResponse all;
  const std::string url = StoreUrl(options);
  std::unique_ptr<storage::ModelStore> store = url.empty() ? nullptr : OpenStore(url);
  std::unique_ptr<v1::AdminService::Stub> stub =
      url.empty() ? v1::AdminService::NewStub(session.Channel()) : nullptr;
  std::string page_token;
  do {
    v1::ListTokensResponse page;
    if (store) {
      auto listed = OrThrow(store->ListTokens("", {1000, page_token}));
      for (auto& token : listed.items) *page.add_tokens() = std::move(token);
      page.set_next_page_token(listed.next_page_token);
    } else {
      grpc::ClientContext context;
      session.SetDeadline(context);
      v1::ListTokensRequest request;
      request.set_page_size(1000);
      request.set_page_token(page_token);
      if (const auto status = stub->ListTokens(&context, request, &page); !status.ok())
        throw RpcError(status);
    }
    for (auto& token : *page.mutable_tokens()) *all.add_tokens() = std::move(token);
    page_token = page.next_page_token();
  } while (!page_token.empty());
  if (session.options.json) {
    std::cout << ToJson(all);
    return;
  }
  for (const v1::Token& token : all.tokens()) std::cout << Describe(token);
}

void Revoke(Session& session, const TokenOptions& options) {
  v1::RevokeTokenResponse response;
  if (const std::string url = StoreUrl(options); !url.empty()) {
    *response.mutable_token() = OrThrow(OpenStore(url)->RevokeToken(options.id));
  } else {
    grpc::ClientContext context;
    session.SetDeadline(context);
    v1::RevokeTokenRequest request;
    request.set_id(options.id);
    auto stub = v1::AdminService::NewStub(session.Channel());
    if (const auto status = stub->RevokeToken(&context, request, &response); !status.ok())
      throw RpcError(status);
  }
  std::cout << (session.options.json ? ToJson(response)
                                     : "revoked token " + Describe(response.token()));
}

CLI::App* AddToken(CLI::App& token, Session& session, const std::string& name,
                   const std::string& description, std::shared_ptr<TokenOptions> options,
                   void (*run)(Session&, const TokenOptions&)) {
  auto* command = token.add_subcommand(name, description);
  command->add_option("--store", options->store,
                      "work on this store directly instead of through the server (env "
                      "SIGHTLINE_STORE): how the first admin token is made");
  command->callback([&session, name, options, run] {
    session.command = "admin token " + name;
    session.action = [&session, options, run] { run(session, *options); };
  });
  return command;
}

}  // namespace

void AddTokenCommands(CLI::App& admin, Session& session) {
  auto options = std::make_shared<TokenOptions>();
  auto* token =
      admin.add_subcommand("token", "Bearer tokens: who may call what, in which namespace");
  token->require_subcommand(1);
  auto* create =
      AddToken(*token, session, "create", "Make a token; prints its secret once", options, Create);
  create->add_option("--role", options->role, "robot | trainer | admin")
      ->required()
      ->check(CLI::IsMember({"robot", "trainer", "admin"}));
  auto* space =
      create->add_option("--namespace", options->space, "the namespace the token works in");
  auto* all = create->add_flag("--all-namespaces", options->all_namespaces,
                               "an admin token that manages the tokens of every namespace and "
                               "reads no data (on the store only)");
  space->excludes(all);
  create->add_option("--description", options->description, "who or what holds it");
  // A robot's token declares its detector once for all of its calls.
  AddNoiseArguments(*create, options->noise, "each model's; a request's own value wins");
  AddToken(*token, session, "list", "List tokens (never their secrets)", options, List);
  AddToken(*token, session, "revoke", "Revoke a token; it is refused from then on", options, Revoke)
      ->add_option("id", options->id, "the token's id (the 16 hex digits after sl_)")
      ->required();
}

}  // namespace sightline::cli
