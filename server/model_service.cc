#include <google/protobuf/util/message_differencer.h>

#include "requests/grpc_status.h"
#include "server/services.h"
#include "storage/model_rules.h"

namespace sightline::server {
namespace {

bool Finished(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

void ToBasicView(v1::SceneModel& model) {
  for (auto& ism : *model.mutable_isms()) {
    for (auto& member : *ism.mutable_members()) member.clear_relations();
  }
}

}  // namespace

grpc::Status ModelService::Learn(grpc::ServerContext* context, const v1::LearnRequest* request,
                                 v1::Job* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateLearn(*request, c_.limits); !s.ok()) return s;
    // Fail fast on a category nobody uploaded, rather than in the job.
    auto demos = c_.store.ListDemonstrations(call.caller.space, request->category(), {1, ""});
    if (!demos.ok()) return requests::ToGrpc(demos.status());
    if (demos->items.empty()) {
      return {grpc::StatusCode::FAILED_PRECONDITION, "category: no demonstrations of '" +
                                                         request->category() +
                                                         "' are stored; upload some first"};
    }
    // A soft cap, as for sessions: replicas accepting jobs at the same
    // moment may pass it by one each.
    auto unfinished = c_.store.CountUnfinishedJobs(call.caller.space);
    if (!unfinished.ok()) return requests::ToGrpc(unfinished.status());
    if (const requests::Limit& cap = c_.limits.max_unfinished_jobs; *unfinished >= cap.value) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "job: namespace " + call.caller.space + " has " + std::to_string(*unfinished) +
                  " learning jobs queued or running, the limit (" + std::string(cap.flag) +
                  "); wait for one to end or cancel one (sightline job cancel ID)"};
    }
    v1::Job job;
    job.set_category(request->category());
    *job.mutable_request() = *request;
    auto created = c_.store.CreateJob(call.caller.space, job);
    if (!created.ok()) return requests::ToGrpc(created.status());
    c_.jobs.Notify();
    *response = std::move(*created);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                                  v1::Job* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->id(), "id", c_.limits); !s.ok()) return s;
    auto job = c_.store.GetJob(call.caller.space, request->id());
    if (!job.ok()) return requests::ToGrpc(job.status());
    *response = std::move(*job);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::WatchJob(grpc::ServerContext* context,
                                    const v1::WatchJobRequest* request,
                                    grpc::ServerWriter<v1::Job>* writer) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->id(), "id", c_.limits); !s.ok()) return s;
    // A watch lasts while its job changes, so it is bounded by --watch-idle-seconds
    // and counted apart from the uploads' streams.
    grpc::Status refused;
    const auto stream = c_.watches.Open(*context, StreamGuard::Limits::kNone, refused);
    if (!stream) return refused;
    v1::Job last;
    bool sent = false;
    auto changed_at = std::chrono::steady_clock::now();
    // Polls the store, so a job run by another process is watched the same way;
    // local progress wakes the loop at once.
    while (true) {
      const uint64_t seen = c_.jobs.changes();
      auto job = c_.store.GetJob(call.caller.space, request->id());
      if (!job.ok()) return requests::ToGrpc(job.status());
      if (!sent || !google::protobuf::util::MessageDifferencer::Equals(last, *job)) {
        if (!writer->Write(*job)) return {grpc::StatusCode::CANCELLED, "watcher went away"};
        last = *job;
        sent = true;
        changed_at = std::chrono::steady_clock::now();
      }
      if (Finished(job->state())) return grpc::Status::OK;
      if (context->IsCancelled()) return {grpc::StatusCode::CANCELLED, "watch cancelled"};
      if (c_.shutting_down)
        return {grpc::StatusCode::UNAVAILABLE, "server shutting down; watch again"};
      if (std::chrono::steady_clock::now() - changed_at >= c_.watch_idle) {
        return {grpc::StatusCode::UNAVAILABLE, "id: job " + request->id() +
                                                   " has not changed for " +
                                                   std::to_string(c_.watch_idle.count()) +
                                                   " s (--watch-idle-seconds); watch again"};
      }
      c_.jobs.WaitForChange(seen, std::chrono::milliseconds(250));
    }
  });
}

grpc::Status ModelService::CancelJob(grpc::ServerContext* context,
                                     const v1::CancelJobRequest* request, v1::Job* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->id(), "id", c_.limits); !s.ok()) return s;
    auto job = c_.store.CancelJob(call.caller.space, request->id());
    if (!job.ok()) return requests::ToGrpc(job.status());
    c_.jobs.Cancelled(request->id());
    *response = std::move(*job);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::ListJobs(grpc::ServerContext* context,
                                    const v1::ListJobsRequest* request,
                                    v1::ListJobsResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateListing(request->category(), "category", request->page_size(),
                                           c_.limits);
        !s.ok())
      return s;
    auto page = c_.store.ListJobs(call.caller.space, request->category(),
                                  {request->page_size(), request->page_token()});
    if (!page.ok()) return requests::ToGrpc(page.status());
    for (auto& job : page->items) *response->add_jobs() = std::move(job);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::ListModels(grpc::ServerContext* context,
                                      const v1::ListModelsRequest* request,
                                      v1::ListModelsResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s =
            requests::ValidateListing(request->name(), "name", request->page_size(), c_.limits);
        !s.ok())
      return s;
    auto page = c_.store.ListModels(call.caller.space, request->name(),
                                    {request->page_size(), request->page_token()});
    if (!page.ok()) return requests::ToGrpc(page.status());
    for (auto& model : page->items) *response->add_models() = std::move(model);
    response->set_next_page_token(page->next_page_token);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::GetModel(grpc::ServerContext* context,
                                    const v1::GetModelRequest* request, v1::SceneModel* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateName(request->name(), "name", c_.limits); !s.ok()) return s;
    if (request->version() < 0)
      return {grpc::StatusCode::INVALID_ARGUMENT, "version: must not be negative"};
    auto model = c_.store.GetModel(call.caller.space, request->name(), request->version(),
                                   request->view() == v1::MODEL_VIEW_FULL);
    if (!model.ok()) return requests::ToGrpc(model.status());
    *response = std::move(*model);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::DeleteModel(grpc::ServerContext* context,
                                       const v1::DeleteModelRequest* request,
                                       v1::DeleteModelResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateName(request->name(), "name", c_.limits); !s.ok()) return s;
    if (request->version() < 0)
      return {grpc::StatusCode::INVALID_ARGUMENT, "version: must not be negative"};
    auto deleted = [&] {
      const ModelCache::WriteGuard writing = c_.cache.Writing(call.caller.space, request->name());
      return c_.store.DeleteModel(call.caller.space, request->name(), request->version());
    }();
    if (!deleted.ok()) return requests::ToGrpc(deleted.status());
    response->set_deleted_versions(*deleted);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::ExportModel(grpc::ServerContext* context,
                                       const v1::ExportModelRequest* request,
                                       v1::SceneModel* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateName(request->name(), "name", c_.limits); !s.ok()) return s;
    auto model =
        c_.store.GetModel(call.caller.space, request->name(), request->version(), /*full=*/true);
    if (!model.ok()) return requests::ToGrpc(model.status());
    *response = std::move(*model);
    return grpc::Status::OK;
  });
}

grpc::Status ModelService::ImportModel(grpc::ServerContext* context,
                                       const v1::ImportModelRequest* request,
                                       v1::SceneModel* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    const v1::SceneModel& model = request->model();
    if (auto s = requests::ValidateName(model.name(), "model.name", c_.limits); !s.ok()) return s;
    if (auto s = storage::CheckModelContent(model); !s.ok()) return requests::ToGrpc(s);
    v1::SceneModel copy = model;
    copy.clear_version();
    auto stored = [&] {
      const ModelCache::WriteGuard writing = c_.cache.Writing(call.caller.space, copy.name());
      return c_.store.PutModel(call.caller.space, copy);
    }();
    if (!stored.ok()) return requests::ToGrpc(stored.status());
    *response = std::move(*stored);
    ToBasicView(*response);
    return grpc::Status::OK;
  });
}

}  // namespace sightline::server
