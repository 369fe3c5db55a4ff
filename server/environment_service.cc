#include "server/rpc_log.h"
#include "server/search_validation.h"
#include "server/services.h"
#include "storage/grpc_status.h"

namespace sightline::server {

grpc::Status EnvironmentService::PutEnvironment(grpc::ServerContext* context,
                                                const v1::PutEnvironmentRequest* request,
                                                v1::Environment* response) {
  RpcLog rpc(c_.log, "PutEnvironment");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.EnvironmentService/PutEnvironment", caller);
      !s.ok())
    return rpc.Done(s);
  const v1::Environment& environment = request->environment();
  if (auto s = ValidateName(environment.name(), "environment.name", c_.limits); !s.ok())
    return rpc.Done(s);
  if (!environment.has_map()) return rpc.Done(Invalid("environment.map", "is required"));
  if (auto s = ValidateOccupancyMap(environment.map(), "environment.map", c_.limits); !s.ok())
    return rpc.Done(s);
  v1::Environment clean;
  clean.set_name(environment.name());
  *clean.mutable_map() = environment.map();
  auto stored = c_.store.PutEnvironment(caller.space, clean);
  if (!stored.ok()) return rpc.Done(ToGrpc(stored.status()));
  *response = std::move(*stored);
  return rpc.Done(grpc::Status::OK);
}

grpc::Status EnvironmentService::GetEnvironment(grpc::ServerContext* context,
                                                const v1::GetEnvironmentRequest* request,
                                                v1::Environment* response) {
  RpcLog rpc(c_.log, "GetEnvironment");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.EnvironmentService/GetEnvironment", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateName(request->name(), "name", c_.limits); !s.ok()) return rpc.Done(s);
  if (request->version() < 0) return rpc.Done(Invalid("version", "must not be negative"));
  auto environment = c_.store.GetEnvironment(caller.space, request->name(), request->version(),
                                             request->include_cells());
  if (!environment.ok()) return rpc.Done(ToGrpc(environment.status()));
  *response = std::move(*environment);
  return rpc.Done(grpc::Status::OK);
}

grpc::Status EnvironmentService::ListEnvironments(grpc::ServerContext* context,
                                                  const v1::ListEnvironmentsRequest* request,
                                                  v1::ListEnvironmentsResponse* response) {
  RpcLog rpc(c_.log, "ListEnvironments");
  Caller caller;
  if (auto s =
          c_.access.Check(*context, "/sightline.v1.EnvironmentService/ListEnvironments", caller);
      !s.ok())
    return rpc.Done(s);
  if (request->page_size() < 0) return rpc.Done(Invalid("page_size", "must not be negative"));
  auto page =
      c_.store.ListEnvironments(caller.space, {request->page_size(), request->page_token()});
  if (!page.ok()) return rpc.Done(ToGrpc(page.status()));
  for (auto& environment : page->items) *response->add_environments() = std::move(environment);
  response->set_next_page_token(page->next_page_token);
  return rpc.Done(grpc::Status::OK);
}

grpc::Status EnvironmentService::DeleteEnvironment(grpc::ServerContext* context,
                                                   const v1::DeleteEnvironmentRequest* request,
                                                   v1::DeleteEnvironmentResponse*) {
  RpcLog rpc(c_.log, "DeleteEnvironment");
  Caller caller;
  if (auto s =
          c_.access.Check(*context, "/sightline.v1.EnvironmentService/DeleteEnvironment", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateName(request->name(), "name", c_.limits); !s.ok()) return rpc.Done(s);
  if (request->version() < 0) return rpc.Done(Invalid("version", "must not be negative"));
  auto deleted = c_.store.DeleteEnvironment(caller.space, request->name(), request->version());
  if (!deleted.ok()) return rpc.Done(ToGrpc(deleted.status()));
  c_.environments.Forget(caller.space, request->name());
  return rpc.Done(grpc::Status::OK);
}

}  // namespace sightline::server
