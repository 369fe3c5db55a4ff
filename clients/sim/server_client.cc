#include "clients/sim/server_client.h"

#include <thread>

namespace sightline::sim {
namespace {

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::OK:
      return "OK";
    case grpc::CANCELLED:
      return "CANCELLED";
    case grpc::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::ABORTED:
      return "ABORTED";
    case grpc::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::DATA_LOSS:
      return "DATA_LOSS";
    default:
      return "ERROR";
  }
}

}  // namespace

RpcError::RpcError(const std::string& method, const grpc::Status& status)
    : std::runtime_error(method + ": " + CodeName(status.error_code()) + ": " +
                         status.error_message()),
      code_(status.error_code()) {}

ServerClient::ServerClient(std::shared_ptr<grpc::Channel> channel, std::chrono::seconds timeout)
    : channel_(std::move(channel)),
      models_(v1::ModelService::NewStub(channel_)),
      recognition_(v1::RecognitionService::NewStub(channel_)),
      environments_(v1::EnvironmentService::NewStub(channel_)),
      search_(v1::SearchService::NewStub(channel_)),
      timeout_(timeout) {}

template <typename Call>
void ServerClient::Timed(const char* method, Call call) {
  // ABORTED is a session write that lost a race: the API says to retry.
  // UNAVAILABLE or CANCELLED (we never cancel) mean the server went away
  // mid-call: retry once it is back, as the session lives in the store. A
  // repeated ReportDetections only refines the poses it already fused.
  for (int attempt = 0;; ++attempt) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + timeout_);
    context.set_wait_for_ready(true);  // ride out a server restart
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status status = call(context);
    server_seconds_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (status.ok()) return;
    if (status.error_code() == grpc::ABORTED && attempt < 3) continue;
    if ((status.error_code() == grpc::UNAVAILABLE || status.error_code() == grpc::CANCELLED) &&
        attempt < 10) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      continue;
    }
    throw RpcError(method, status);
  }
}

std::vector<v1::SceneModel> ServerClient::ListModels() {
  std::vector<v1::SceneModel> models;
  v1::ListModelsRequest request;
  request.set_page_size(1000);
  do {
    v1::ListModelsResponse response;
    Timed("ListModels",
          [&](grpc::ClientContext& c) { return models_->ListModels(&c, request, &response); });
    models.insert(models.end(), response.models().begin(), response.models().end());
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  return models;
}

std::optional<v1::Environment> ServerClient::GetEnvironment(const std::string& name) {
  v1::GetEnvironmentRequest request;
  request.set_name(name);
  v1::Environment environment;
  try {
    Timed("GetEnvironment", [&](grpc::ClientContext& c) {
      return environments_->GetEnvironment(&c, request, &environment);
    });
  } catch (const RpcError& e) {
    if (e.code() == grpc::NOT_FOUND) return std::nullopt;
    throw;
  }
  return environment;
}

v1::Environment ServerClient::PutEnvironment(const v1::PutEnvironmentRequest& request) {
  v1::Environment stored;
  Timed("PutEnvironment", [&](grpc::ClientContext& c) {
    return environments_->PutEnvironment(&c, request, &stored);
  });
  return stored;
}

v1::RecognizeResponse ServerClient::Recognize(const v1::RecognizeRequest& request) {
  v1::RecognizeResponse response;
  Timed("Recognize",
        [&](grpc::ClientContext& c) { return recognition_->Recognize(&c, request, &response); });
  return response;
}

v1::NextBestViewResponse ServerClient::NextBestView(const v1::NextBestViewRequest& request) {
  v1::NextBestViewResponse response;
  Timed("NextBestView",
        [&](grpc::ClientContext& c) { return recognition_->NextBestView(&c, request, &response); });
  return response;
}

v1::SearchSession ServerClient::StartSearch(const v1::StartSearchRequest& request) {
  v1::SearchSession session;
  Timed("StartSearch",
        [&](grpc::ClientContext& c) { return search_->StartSearch(&c, request, &session); });
  return session;
}

v1::ReportDetectionsResponse ServerClient::ReportDetections(
    const v1::ReportDetectionsRequest& request) {
  v1::ReportDetectionsResponse response;
  Timed("ReportDetections",
        [&](grpc::ClientContext& c) { return search_->ReportDetections(&c, request, &response); });
  return response;
}

v1::NextBestViewResponse ServerClient::NextView(const v1::NextViewRequest& request) {
  v1::NextBestViewResponse response;
  Timed("NextView",
        [&](grpc::ClientContext& c) { return search_->NextView(&c, request, &response); });
  return response;
}

v1::SearchSession ServerClient::GetSearch(const std::string& session_id) {
  v1::GetSearchRequest request;
  request.set_session_id(session_id);
  v1::SearchSession session;
  Timed("GetSearch",
        [&](grpc::ClientContext& c) { return search_->GetSearch(&c, request, &session); });
  return session;
}

v1::SearchSession ServerClient::EndSearch(const std::string& session_id) {
  v1::EndSearchRequest request;
  request.set_session_id(session_id);
  v1::SearchSession session;
  Timed("EndSearch",
        [&](grpc::ClientContext& c) { return search_->EndSearch(&c, request, &session); });
  return session;
}

}  // namespace sightline::sim
