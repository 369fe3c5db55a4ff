// AdminService: access tokens. The secret leaves the server once, in the
// CreateToken answer; logs name tokens by id only. An admin manages the
// tokens of its own namespace; another namespace's tokens are absent to it,
// as its other records are.

#include "auth/access_policy.h"
#include "auth/token_secret.h"
#include "requests/grpc_status.h"
#include "server/services.h"
#include "storage/token_rules.h"

namespace sightline::server {

grpc::Status AdminService::CreateToken(grpc::ServerContext* context,
                                       const v1::CreateTokenRequest* request,
                                       v1::CreateTokenResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateCreateToken(*request, c_.limits); !s.ok()) return s;
    if (request->namespace_() == auth::kAllNamespaces) {
      return {grpc::StatusCode::PERMISSION_DENIED,
              "namespace: a token of all namespaces is made on the store only (sightline admin "
              "token create --all-namespaces --store URL)"};
    }
    if (!call.caller.Administers(request->namespace_())) {
      return {grpc::StatusCode::PERMISSION_DENIED,
              "namespace: token " + call.caller.token_id + " manages the tokens of namespace " +
                  call.caller.space + " only, not of " + request->namespace_()};
    }
    const std::optional<auth::IssuedSecret> issued = auth::IssueSecret();
    if (!issued.has_value()) {
      return {grpc::StatusCode::INTERNAL, "no randomness for a new token"};
    }
    auto stored = c_.store.PutToken(auth::StoredTokenOf(*issued, *request));
    if (!stored.ok()) return requests::ToGrpc(stored.status());
    c_.log.Info("token.created", {{"token", stored->id()},
                                  {"role", auth::RoleName(stored->role())},
                                  {"namespace", stored->namespace_()},
                                  {"by", call.caller.token_id}});
    *response->mutable_token() = std::move(*stored);
    response->set_secret(issued->secret);
    return grpc::Status::OK;
  });
}

grpc::Status AdminService::ListTokens(grpc::ServerContext* context,
                                      const v1::ListTokensRequest* request,
                                      v1::ListTokensResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (request->page_size() < 0) return requests::Invalid("page_size", "must not be negative");
    auto page = c_.store.ListTokens(call.caller.all_namespaces ? "" : call.caller.space,
                                    {request->page_size(), request->page_token()});
    if (!page.ok()) return requests::ToGrpc(page.status());
    for (auto& token : page->items) *response->add_tokens() = std::move(token);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

grpc::Status AdminService::RevokeToken(grpc::ServerContext* context,
                                       const v1::RevokeTokenRequest* request,
                                       v1::RevokeTokenResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->id(), "id", c_.limits); !s.ok()) return s;
    auto stored = c_.store.GetToken(request->id());
    if (!stored.ok()) return requests::ToGrpc(stored.status());
    if (!call.caller.Administers(stored->token().namespace_())) {
      return requests::ToGrpc(storage::TokenNotFound(request->id()));
    }
    auto revoked = c_.store.RevokeToken(request->id());
    if (!revoked.ok()) return requests::ToGrpc(revoked.status());
    c_.access.Forget(request->id());
    c_.log.Info("token.revoked", {{"token", request->id()}, {"by", call.caller.token_id}});
    *response->mutable_token() = std::move(*revoked);
    return grpc::Status::OK;
  });
}

}  // namespace sightline::server
