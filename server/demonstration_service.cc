#include "requests/grpc_status.h"
#include "server/services.h"

namespace sightline::server {

grpc::Status DemonstrationService::UploadDemonstration(
    grpc::ServerContext* context, grpc::ServerReader<v1::UploadDemonstrationRequest>* reader,
    v1::Demonstration* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    grpc::Status refused;
    const auto stream = c_.streams.Open(*context, StreamGuard::Limits::kIdleAndTime, refused);
    if (!stream) return refused;
    // A stream the guard ended: the client sees CANCELLED; the log says why.
    const auto ended_by_server = [&]() -> std::optional<grpc::Status> {
      switch (stream->ended()) {
        case StreamGuard::Ended::kIdle:
          return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                              "stream: no message within --stream-idle-seconds; nothing stored");
        case StreamGuard::Ended::kTime:
          return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                              "stream: longer than --max-call-seconds; nothing stored");
        case StreamGuard::Ended::kNo:
          break;
      }
      return std::nullopt;
    };
    v1::UploadDemonstrationRequest part;
    if (!reader->Read(&part)) {
      if (auto ended = ended_by_server()) return *ended;
      return {grpc::StatusCode::INVALID_ARGUMENT, "header: the stream ended before its header"};
    }
    stream->Touch();
    if (!part.has_header()) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "header: the first message must carry the header"};
    }
    if (auto s = requests::ValidateHeader(part.header(), c_.limits); !s.ok()) return s;

    v1::Demonstration demo;
    demo.set_category(part.header().category());
    demo.set_source(part.header().source());
    demo.set_idempotency_key(part.header().idempotency_key());
    *demo.mutable_object_types() = part.header().object_types();
    const int expected = part.header().snapshot_count();
    int message = 1;
    while (reader->Read(&part)) {
      stream->Touch();
      if (auto s = call.budget.Check(); !s.ok()) {
        // The guard marks a stream it ends before cancelling it: a cancel
        // seen here may be the guard's, not the client's.
        if (auto ended = ended_by_server()) return *ended;
        return s;
      }
      const std::string where = "message " + std::to_string(message++);
      if (!part.has_batch()) {
        return {grpc::StatusCode::INVALID_ARGUMENT, "header: " + where + " repeats the header"};
      }
      for (auto& snapshot : *part.mutable_batch()->mutable_snapshots()) {
        const int index = demo.snapshots_size();
        if (index >= c_.limits.max_snapshots_per_demonstration.value) {
          return requests::OverLimit("snapshots", index + 1LL,
                                     c_.limits.max_snapshots_per_demonstration, "snapshots");
        }
        if (auto s = requests::ValidateObjects(snapshot.objects(),
                                               "snapshots[" + std::to_string(index) + "].objects",
                                               c_.limits.max_objects_per_snapshot, c_.limits);
            !s.ok()) {
          return s;
        }
        *demo.add_snapshots() = std::move(snapshot);
      }
    }
    // A cancelled client also ends the stream; only a clean end may store.
    if (auto ended = ended_by_server()) return *ended;
    if (context->IsCancelled()) {
      return {grpc::StatusCode::CANCELLED, "upload cancelled by the client; nothing stored"};
    }
    if (expected > 0 && demo.snapshots_size() != expected) {
      return {grpc::StatusCode::ABORTED,
              "snapshots: the header announced " + std::to_string(expected) +
                  " snapshots but the stream carried " + std::to_string(demo.snapshots_size()) +
                  "; nothing stored"};
    }
    if (demo.snapshots_size() == 0) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "snapshots: a demonstration needs at least one snapshot"};
    }
    auto stored = c_.store.PutDemonstration(call.caller.space, demo);
    if (!stored.ok()) return requests::ToGrpc(stored.status());
    *response = *stored;
    c_.log.Info("demonstration.stored", {{"id", stored->id()},
                                         {"category", stored->category()},
                                         {"snapshots", stored->snapshot_count()}});
    return grpc::Status::OK;
  });
}

grpc::Status DemonstrationService::ListDemonstrations(grpc::ServerContext* context,
                                                      const v1::ListDemonstrationsRequest* request,
                                                      v1::ListDemonstrationsResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateListing(request->category(), "category", request->page_size(),
                                           c_.limits);
        !s.ok())
      return s;
    auto page = c_.store.ListDemonstrations(call.caller.space, request->category(),
                                            {request->page_size(), request->page_token()});
    if (!page.ok()) return requests::ToGrpc(page.status());
    for (auto& demo : page->items) *response->add_demonstrations() = std::move(demo);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

grpc::Status DemonstrationService::GetDemonstration(grpc::ServerContext* context,
                                                    const v1::GetDemonstrationRequest* request,
                                                    v1::Demonstration* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->id(), "id", c_.limits); !s.ok()) return s;
    auto demo =
        c_.store.GetDemonstration(call.caller.space, request->id(), request->include_snapshots());
    if (!demo.ok()) return requests::ToGrpc(demo.status());
    *response = std::move(*demo);
    return grpc::Status::OK;
  });
}

grpc::Status DemonstrationService::DeleteDemonstration(
    grpc::ServerContext* context, const v1::DeleteDemonstrationRequest* request,
    v1::DeleteDemonstrationResponse*) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->id(), "id", c_.limits); !s.ok()) return s;
    return requests::ToGrpc(c_.store.DeleteDemonstration(call.caller.space, request->id()));
  });
}

}  // namespace sightline::server
