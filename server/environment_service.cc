#include <algorithm>
#include <limits>

#include "requests/grpc_status.h"
#include "requests/search_validation.h"
#include "server/services.h"

namespace sightline::server {

grpc::Status EnvironmentService::PutEnvironment(grpc::ServerContext* context,
                                                const v1::PutEnvironmentRequest* request,
                                                v1::Environment* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    const v1::Environment& environment = request->environment();
    if (auto s = requests::ValidateName(environment.name(), "environment.name", c_.limits); !s.ok())
      return s;
    if (!environment.has_map()) return requests::Invalid("environment.map", "is required");
    if (auto s = requests::ValidateOccupancyMap(environment.map(), "environment.map", c_.limits);
        !s.ok())
      return s;
    v1::Environment clean;
    clean.set_name(environment.name());
    *clean.mutable_map() = environment.map();
    auto stored = c_.store.PutEnvironment(call.caller.space, clean);
    if (!stored.ok()) return requests::ToGrpc(stored.status());
    // Each version is a whole map (up to hundreds of MB): older ones go. The
    // new version is stored whatever happens to the old.
    const int keep = static_cast<int>(
        std::min<long long>(c_.limits.environment_versions.value, std::numeric_limits<int>::max()));
    if (auto pruned = c_.store.PruneEnvironment(call.caller.space, environment.name(), keep);
        !pruned.ok()) {
      c_.log.Warn("environment.prune_failed",
                  {{"environment", environment.name()}, {"error", pruned.status().message()}});
    }
    *response = std::move(*stored);
    return grpc::Status::OK;
  });
}

grpc::Status EnvironmentService::GetEnvironment(grpc::ServerContext* context,
                                                const v1::GetEnvironmentRequest* request,
                                                v1::Environment* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateName(request->name(), "name", c_.limits); !s.ok()) return s;
    if (request->version() < 0) return requests::Invalid("version", "must not be negative");
    auto environment = c_.store.GetEnvironment(call.caller.space, request->name(),
                                               request->version(), request->include_cells());
    if (!environment.ok()) return requests::ToGrpc(environment.status());
    *response = std::move(*environment);
    return grpc::Status::OK;
  });
}

grpc::Status EnvironmentService::ListEnvironments(grpc::ServerContext* context,
                                                  const v1::ListEnvironmentsRequest* request,
                                                  v1::ListEnvironmentsResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (request->page_size() < 0) return requests::Invalid("page_size", "must not be negative");
    auto page =
        c_.store.ListEnvironments(call.caller.space, {request->page_size(), request->page_token()});
    if (!page.ok()) return requests::ToGrpc(page.status());
    for (auto& environment : page->items) *response->add_environments() = std::move(environment);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

grpc::Status EnvironmentService::DeleteEnvironment(grpc::ServerContext* context,
                                                   const v1::DeleteEnvironmentRequest* request,
                                                   v1::DeleteEnvironmentResponse*) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateName(request->name(), "name", c_.limits); !s.ok()) return s;
    if (request->version() < 0) return requests::Invalid("version", "must not be negative");
    auto deleted =
        c_.store.DeleteEnvironment(call.caller.space, request->name(), request->version());
    if (!deleted.ok()) return requests::ToGrpc(deleted.status());
    c_.environments.Forget(call.caller.space, request->name());
    return grpc::Status::OK;
  });
}

}  // namespace sightline::server
