#pragma once
// The gRPC services of sightlined. Each method is Serve(...) around a body
// that validates, converts, calls core/ or storage/, converts back and maps
// errors; nothing else.

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

#include "core/next_best_view/prediction_cloud.h"
#include "core/scene_object.h"
#include "core/search/demonstrated_places.h"
#include "core/search/direct_search.h"
#include "requests/validation.h"
#include "server/access_control.h"
#include "server/call_budget.h"
#include "server/calls_under_way.h"
#include "server/environment_cache.h"
#include "server/job_runner.h"
#include "server/logger.h"
#include "server/model_cache.h"
#include "server/planning_pool.h"
#include "server/stream_guard.h"
#include "sightline/v1/admin.grpc.pb.h"
#include "sightline/v1/demonstration.grpc.pb.h"
#include "sightline/v1/model.grpc.pb.h"
#include "sightline/v1/recognition.grpc.pb.h"
#include "sightline/v1/search.grpc.pb.h"
#include "storage/model_store.h"

namespace sightline::server {

// What the services share.
struct ServiceContext {
  storage::ModelStore& store;
  AccessControl& access;
  ModelCache& cache;
  JobRunner& jobs;
  Logger& log;
  requests::Limits limits;
  std::atomic<bool>& shutting_down;
  CallsUnderWay& calls;  // every call Serve runs
  EnvironmentCache& environments;
  StreamGuard& streams;                   // caps and watches upload streams
  StreamGuard& watches;                   // caps WatchJob streams
  const core::SymmetryTable& symmetries;  // of the object database
  const core::NormalTable& normals;       // of the object database
  PlanningPool& planning;                 // where next-best-view calls run
  // A search session untouched this long expires; one untouched for the
  // retention is deleted.
  std::chrono::seconds session_timeout{1800};
  std::chrono::seconds session_retention{7 * 24 * 3600};
  std::chrono::seconds max_call{300};  // the longest a call may run (CallBudget)
  // A WatchJob stream whose job has not changed this long ends (UNAVAILABLE).
  std::chrono::seconds watch_idle;
};

// What every handler starts from: who calls and how long the call may run.
struct Call {
  const Caller& caller;
  const CallBudget& budget;  // --max-call-seconds and the client's deadline
};

// The start every handler shares, and the only one: the call is counted
// (a shutdown waits for it) or, once the server is shutting down, refused
// so the client tries another replica; then the call's budget, and
// AccessControl::Check (its refusal is the call's answer). Then `body(call)`
// validates, converts, calls core/ or the store and converts back.
// Logging and metrics are RpcInterceptor's.
template <typename Body>
grpc::Status Serve(const ServiceContext& c, const grpc::ServerContext& context, Body&& body) {
  const CallsUnderWay::Scope counted(c.calls);
  if (c.shutting_down)
    return {grpc::StatusCode::UNAVAILABLE, "server shutting down; call again or another replica"};
  const CallBudget budget(context, c.max_call);
  Caller caller;
  if (grpc::Status s = c.access.Check(context, caller); !s.ok()) return s;
  return body(Call{caller, budget});
}

class DemonstrationService final : public v1::DemonstrationService::Service {
 public:
  explicit DemonstrationService(ServiceContext context) : c_(context) {}
  grpc::Status UploadDemonstration(grpc::ServerContext* context,
                                   grpc::ServerReader<v1::UploadDemonstrationRequest>* reader,
                                   v1::Demonstration* response) override;
  grpc::Status ListDemonstrations(grpc::ServerContext* context,
                                  const v1::ListDemonstrationsRequest* request,
                                  v1::ListDemonstrationsResponse* response) override;
  grpc::Status GetDemonstration(grpc::ServerContext* context,
                                const v1::GetDemonstrationRequest* request,
                                v1::Demonstration* response) override;
  grpc::Status DeleteDemonstration(grpc::ServerContext* context,
                                   const v1::DeleteDemonstrationRequest* request,
                                   v1::DeleteDemonstrationResponse* response) override;

 private:
  ServiceContext c_;
};

class ModelService final : public v1::ModelService::Service {
 public:
  explicit ModelService(ServiceContext context) : c_(context) {}
  grpc::Status Learn(grpc::ServerContext* context, const v1::LearnRequest* request,
                     v1::Job* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::Job* response) override;
  grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                        grpc::ServerWriter<v1::Job>* writer) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const v1::CancelJobRequest* request,
                         v1::Job* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status ListModels(grpc::ServerContext* context, const v1::ListModelsRequest* request,
                          v1::ListModelsResponse* response) override;
  grpc::Status GetModel(grpc::ServerContext* context, const v1::GetModelRequest* request,
                        v1::SceneModel* response) override;
  grpc::Status DeleteModel(grpc::ServerContext* context, const v1::DeleteModelRequest* request,
                           v1::DeleteModelResponse* response) override;
  grpc::Status ExportModel(grpc::ServerContext* context, const v1::ExportModelRequest* request,
                           v1::SceneModel* response) override;
  grpc::Status ImportModel(grpc::ServerContext* context, const v1::ImportModelRequest* request,
                           v1::SceneModel* response) override;

 private:
  ServiceContext c_;
};

class RecognitionService final : public v1::RecognitionService::Service {
 public:
  explicit RecognitionService(ServiceContext context) : c_(context) {}
  grpc::Status Recognize(grpc::ServerContext* context, const v1::RecognizeRequest* request,
                         v1::RecognizeResponse* response) override;
  grpc::Status PredictPoses(grpc::ServerContext* context, const v1::PredictPosesRequest* request,
                            v1::PredictPosesResponse* response) override;
  grpc::Status NextBestView(grpc::ServerContext* context, const v1::NextBestViewRequest* request,
                            v1::NextBestViewResponse* response) override;

 private:
  ServiceContext c_;
};

class EnvironmentService final : public v1::EnvironmentService::Service {
 public:
  explicit EnvironmentService(ServiceContext context) : c_(context) {}
  grpc::Status PutEnvironment(grpc::ServerContext*, const v1::PutEnvironmentRequest*,
                              v1::Environment*) override;
  grpc::Status GetEnvironment(grpc::ServerContext*, const v1::GetEnvironmentRequest*,
                              v1::Environment*) override;
  grpc::Status ListEnvironments(grpc::ServerContext*, const v1::ListEnvironmentsRequest*,
                                v1::ListEnvironmentsResponse*) override;
  grpc::Status DeleteEnvironment(grpc::ServerContext*, const v1::DeleteEnvironmentRequest*,
                                 v1::DeleteEnvironmentResponse*) override;

 private:
  ServiceContext c_;
};

// Search sessions: the server side of a robot's scene search (search.md §5).
// Every call reads the session from the store and writes it back under its
// revision, so any replica can serve the next call.
class SearchService final : public v1::SearchService::Service {
 public:
  explicit SearchService(ServiceContext context) : c_(context) {}
  grpc::Status StartSearch(grpc::ServerContext*, const v1::StartSearchRequest*,
                           v1::SearchSession*) override;
  grpc::Status ReportDetections(grpc::ServerContext*, const v1::ReportDetectionsRequest*,
                                v1::ReportDetectionsResponse*) override;
  grpc::Status NextView(grpc::ServerContext*, const v1::NextViewRequest*,
                        v1::NextBestViewResponse*) override;
  grpc::Status GetSearch(grpc::ServerContext*, const v1::GetSearchRequest*,
                         v1::SearchSession*) override;
  grpc::Status EndSearch(grpc::ServerContext*, const v1::EndSearchRequest*,
                         v1::SearchSession*) override;

 private:
  using Change = std::function<grpc::Status(v1::SearchSession&)>;
  // Reads the session of namespace `space`, applies `change` and writes it
  // back, again from a fresh read if another call changed it meanwhile.
  grpc::Status Modify(const std::string& space, const std::string& id, const Change& change,
                      v1::SearchSession& out);
  // The stored session of namespace `space`; an idle ACTIVE one is expired
  // first.
  grpc::Status Load(const std::string& space, const std::string& id, v1::SearchSession& out);
  void SweepExpired();
  // The demonstrated objects of a model version of namespace `space`, read
  // once from the store.
  storage::StatusOr<std::shared_ptr<const std::vector<core::DemonstratedObject>>> Demonstrated(
      const std::string& space, const std::string& category, int64_t version);

  // The direct search's hypotheses over an environment version's map for
  // these options and camera (keyed by what varies between robots), marked
  // reachable or not, computed once.
  std::shared_ptr<const std::vector<core::DirectHypothesis>> DirectHypotheses(
      const std::string& space, const EnvironmentCache::Entry& environment,
      const core::DirectSearchOptions& options, const core::CameraModel& camera);

  ServiceContext c_;
  std::atomic<int64_t> last_sweep_s_{0};
  std::mutex direct_mutex_;
  std::map<std::tuple<std::string, std::string, int64_t, std::vector<double>>,
           std::shared_ptr<const std::vector<core::DirectHypothesis>>>
      direct_;
  std::mutex demonstrated_mutex_;
  std::map<std::tuple<std::string, std::string, int64_t>,
           std::shared_ptr<const std::vector<core::DemonstratedObject>>>
      demonstrated_;
};

// Access tokens (docs/security.md): created, listed and revoked by admins.
class AdminService final : public v1::AdminService::Service {
 public:
  explicit AdminService(ServiceContext context) : c_(context) {}
  grpc::Status CreateToken(grpc::ServerContext*, const v1::CreateTokenRequest*,
                           v1::CreateTokenResponse*) override;
  grpc::Status ListTokens(grpc::ServerContext*, const v1::ListTokensRequest*,
                          v1::ListTokensResponse*) override;
  grpc::Status RevokeToken(grpc::ServerContext*, const v1::RevokeTokenRequest*,
                           v1::RevokeTokenResponse*) override;

 private:
  ServiceContext c_;
};

}  // namespace sightline::server
