#pragma once
// The simulator's view of sightlined: the few RPCs a robot needs, each with
// a deadline, waiting for the server while it is unavailable (a restarted
// server continues the stored session), and the time spent in them.

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sightline/v1/model.grpc.pb.h"
#include "sightline/v1/recognition.grpc.pb.h"
#include "sightline/v1/search.grpc.pb.h"

namespace sightline::sim {

// A failed RPC; what() is "<Method>: <CODE>: <message>".
class RpcError : public std::runtime_error {
 public:
  RpcError(const std::string& method, const grpc::Status& status);
  grpc::StatusCode code() const { return code_; }

 private:
  grpc::StatusCode code_;
};

class ServerClient {
 public:
  ServerClient(std::shared_ptr<grpc::Channel> channel,
               std::chrono::seconds timeout = std::chrono::seconds(300));

  // Every model's newest version (all pages).
  std::vector<v1::SceneModel> ListModels();
  // nullopt when there is no such environment.
  std::optional<v1::Environment> GetEnvironment(const std::string& name);
  v1::Environment PutEnvironment(const v1::PutEnvironmentRequest& request);
  v1::RecognizeResponse Recognize(const v1::RecognizeRequest& request);
  v1::NextBestViewResponse NextBestView(const v1::NextBestViewRequest& request);
  v1::SearchSession StartSearch(const v1::StartSearchRequest& request);
  v1::ReportDetectionsResponse ReportDetections(const v1::ReportDetectionsRequest& request);
  v1::NextBestViewResponse NextView(const v1::NextViewRequest& request);
  v1::SearchSession GetSearch(const std::string& session_id);
  v1::SearchSession EndSearch(const std::string& session_id);

  // Wall time spent in RPCs so far.
  double server_seconds() const { return server_seconds_; }

 private:
  template <typename Call>
  void Timed(const char* method, Call call);

  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::ModelService::Stub> models_;
  std::unique_ptr<v1::RecognitionService::Stub> recognition_;
  std::unique_ptr<v1::EnvironmentService::Stub> environments_;
  std::unique_ptr<v1::SearchService::Stub> search_;
  std::chrono::seconds timeout_;
  double server_seconds_ = 0;
};

}  // namespace sightline::sim
