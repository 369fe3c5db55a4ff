// AdminService: access tokens. The secret leaves the server once, in the
// CreateToken answer; logs name tokens by id only.

#include "auth/access_policy.h"
#include "auth/token_secret.h"
#include "server/rpc_log.h"
#include "server/services.h"
#include "storage/grpc_status.h"

namespace sightline::server {

grpc::Status AdminService::CreateToken(grpc::ServerContext* context,
                                       const v1::CreateTokenRequest* request,
                                       v1::CreateTokenResponse* response) {
  RpcLog rpc(c_.log, "CreateToken");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.AdminService/CreateToken", caller); !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateCreateToken(*request, c_.limits); !s.ok()) return rpc.Done(s);
  const std::optional<auth::IssuedSecret> issued = auth::IssueSecret();
  if (!issued.has_value()) {
    return rpc.Done({grpc::StatusCode::INTERNAL, "no randomness for a new token"});
  }
  auto stored = c_.store.PutToken(
      auth::StoredTokenOf(*issued, request->role(), request->namespace_(), request->description()));
  if (!stored.ok()) return rpc.Done(ToGrpc(stored.status()));
  c_.log.Info("token.created", {{"token", stored->id()},
                                {"role", auth::RoleName(stored->role())},
                                {"namespace", stored->namespace_()},
                                {"by", caller.token_id}});
  *response->mutable_token() = std::move(*stored);
  response->set_secret(issued->secret);
  return rpc.Done(grpc::Status::OK);
}

grpc::Status AdminService::ListTokens(grpc::ServerContext* context,
                                      const v1::ListTokensRequest* request,
                                      v1::ListTokensResponse* response) {
  RpcLog rpc(c_.log, "ListTokens");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.AdminService/ListTokens", caller); !s.ok())
    return rpc.Done(s);
  if (request->page_size() < 0) return rpc.Done(Invalid("page_size", "must not be negative"));
  auto page = c_.store.ListTokens({request->page_size(), request->page_token()});
  if (!page.ok()) return rpc.Done(ToGrpc(page.status()));
  for (auto& token : page->items) *response->add_tokens() = std::move(token);
  response->set_next_page_token(page->next_page_token);
  return rpc.Done(grpc::Status::OK);
}

grpc::Status AdminService::RevokeToken(grpc::ServerContext* context,
                                       const v1::RevokeTokenRequest* request,
                                       v1::RevokeTokenResponse* response) {
  RpcLog rpc(c_.log, "RevokeToken");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.AdminService/RevokeToken", caller); !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateId(request->id(), "id", c_.limits); !s.ok()) return rpc.Done(s);
  auto revoked = c_.store.RevokeToken(request->id());
  if (!revoked.ok()) return rpc.Done(ToGrpc(revoked.status()));
  c_.access.Forget(request->id());
  c_.log.Info("token.revoked", {{"token", request->id()}, {"by", caller.token_id}});
  *response->mutable_token() = std::move(*revoked);
  return rpc.Done(grpc::Status::OK);
}

}  // namespace sightline::server
