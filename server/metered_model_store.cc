#include "server/metered_model_store.h"

namespace sightline::server {

namespace {

const storage::Status& StatusOf(const storage::Status& status) { return status; }
template <typename T>
const storage::Status& StatusOf(const storage::StatusOr<T>& result) {
  return result.status();
}

std::string_view ResultName(storage::Code code) {
  switch (code) {
    case storage::Code::kOk:
      return "ok";
    case storage::Code::kNotFound:
      return "not_found";
    case storage::Code::kAlreadyExists:
      return "already_exists";
    case storage::Code::kInvalidArgument:
      return "invalid_argument";
    case storage::Code::kFailedPrecondition:
      return "failed_precondition";
    case storage::Code::kAborted:
      return "aborted";
    case storage::Code::kUnavailable:
      return "unavailable";
    case storage::Code::kDataLoss:
      return "data_loss";
    case storage::Code::kInternal:
      return "internal";
  }
  return "internal";
}

}  // namespace

template <typename Call>
auto MeteredModelStore::Timed(std::string_view operation, Call call) {
  const auto start = std::chrono::steady_clock::now();
  auto result = call();
  metrics_.ObserveStore(
      operation, ResultName(StatusOf(result).code()),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return result;
}

using storage::Page;
using storage::PageRequest;
using storage::Status;
using storage::StatusOr;

StatusOr<v1::Demonstration> MeteredModelStore::PutDemonstration(std::string_view space,
                                                                const v1::Demonstration& demo) {
  return Timed("PutDemonstration", [&] { return store_.PutDemonstration(space, demo); });
}
StatusOr<v1::Demonstration> MeteredModelStore::GetDemonstration(std::string_view space,
                                                                std::string_view id,
                                                                bool include_snapshots) {
  return Timed("GetDemonstration",
               [&] { return store_.GetDemonstration(space, id, include_snapshots); });
}
StatusOr<Page<v1::Demonstration>> MeteredModelStore::ListDemonstrations(std::string_view space,
                                                                        std::string_view category,
                                                                        const PageRequest& page) {
  return Timed("ListDemonstrations",
               [&] { return store_.ListDemonstrations(space, category, page); });
}
Status MeteredModelStore::DeleteDemonstration(std::string_view space, std::string_view id) {
  return Timed("DeleteDemonstration", [&] { return store_.DeleteDemonstration(space, id); });
}
StatusOr<std::vector<v1::Demonstration>> MeteredModelStore::LoadCategory(
    std::string_view space, std::string_view category) {
  return Timed("LoadCategory", [&] { return store_.LoadCategory(space, category); });
}
StatusOr<v1::SceneModel> MeteredModelStore::PutModel(std::string_view space,
                                                     const v1::SceneModel& model) {
  return Timed("PutModel", [&] { return store_.PutModel(space, model); });
}
StatusOr<v1::SceneModel> MeteredModelStore::GetModel(std::string_view space, std::string_view name,
                                                     int64_t version, bool full) {
  return Timed("GetModel", [&] { return store_.GetModel(space, name, version, full); });
}
StatusOr<Page<v1::SceneModel>> MeteredModelStore::ListModels(std::string_view space,
                                                             std::string_view name,
                                                             const PageRequest& page) {
  return Timed("ListModels", [&] { return store_.ListModels(space, name, page); });
}
StatusOr<int> MeteredModelStore::DeleteModel(std::string_view space, std::string_view name,
                                             int64_t version) {
  return Timed("DeleteModel", [&] { return store_.DeleteModel(space, name, version); });
}
StatusOr<std::map<std::string, int64_t>> MeteredModelStore::LatestModelVersions(
    std::string_view space) {
  return Timed("LatestModelVersions", [&] { return store_.LatestModelVersions(space); });
}
StatusOr<bool> MeteredModelStore::WaitForModelChange(std::chrono::milliseconds timeout) {
  return store_.WaitForModelChange(timeout);
}
StatusOr<v1::Job> MeteredModelStore::CreateJob(std::string_view space, const v1::Job& job) {
  return Timed("CreateJob", [&] { return store_.CreateJob(space, job); });
}
StatusOr<v1::Job> MeteredModelStore::GetJob(std::string_view space, std::string_view id) {
  return Timed("GetJob", [&] { return store_.GetJob(space, id); });
}
StatusOr<Page<v1::Job>> MeteredModelStore::ListJobs(std::string_view space,
                                                    std::string_view category,
                                                    const PageRequest& page) {
  return Timed("ListJobs", [&] { return store_.ListJobs(space, category, page); });
}
StatusOr<int64_t> MeteredModelStore::CountUnfinishedJobs(std::string_view space) {
  return Timed("CountUnfinishedJobs", [&] { return store_.CountUnfinishedJobs(space); });
}
StatusOr<std::optional<v1::Job>> MeteredModelStore::ClaimJob(std::string_view worker,
                                                             std::chrono::seconds lease) {
  return Timed("ClaimJob", [&] { return store_.ClaimJob(worker, lease); });
}
Status MeteredModelStore::UpdateJob(std::string_view worker, const v1::Job& job,
                                    std::chrono::seconds lease) {
  return Timed("UpdateJob", [&] { return store_.UpdateJob(worker, job, lease); });
}
StatusOr<v1::SceneModel> MeteredModelStore::CompleteJob(std::string_view worker, const v1::Job& job,
                                                        const v1::SceneModel& model) {
  return Timed("CompleteJob", [&] { return store_.CompleteJob(worker, job, model); });
}
StatusOr<v1::Job> MeteredModelStore::CancelJob(std::string_view space, std::string_view id) {
  return Timed("CancelJob", [&] { return store_.CancelJob(space, id); });
}
Status MeteredModelStore::ReleaseJobs(std::string_view worker) {
  return Timed("ReleaseJobs", [&] { return store_.ReleaseJobs(worker); });
}
StatusOr<v1::Environment> MeteredModelStore::PutEnvironment(std::string_view space,
                                                            const v1::Environment& environment) {
  return Timed("PutEnvironment", [&] { return store_.PutEnvironment(space, environment); });
}
StatusOr<v1::Environment> MeteredModelStore::GetEnvironment(std::string_view space,
                                                            std::string_view name, int64_t version,
                                                            bool include_cells) {
  return Timed("GetEnvironment",
               [&] { return store_.GetEnvironment(space, name, version, include_cells); });
}
StatusOr<Page<v1::Environment>> MeteredModelStore::ListEnvironments(std::string_view space,
                                                                    const PageRequest& page) {
  return Timed("ListEnvironments", [&] { return store_.ListEnvironments(space, page); });
}
StatusOr<int> MeteredModelStore::PruneEnvironment(std::string_view space, std::string_view name,
                                                  int keep) {
  return Timed("PruneEnvironment", [&] { return store_.PruneEnvironment(space, name, keep); });
}
StatusOr<int> MeteredModelStore::DeleteEnvironment(std::string_view space, std::string_view name,
                                                   int64_t version) {
  return Timed("DeleteEnvironment", [&] { return store_.DeleteEnvironment(space, name, version); });
}
StatusOr<v1::SearchSession> MeteredModelStore::CreateSearch(std::string_view space,
                                                            const v1::SearchSession& session) {
  return Timed("CreateSearch", [&] { return store_.CreateSearch(space, session); });
}
StatusOr<v1::SearchSession> MeteredModelStore::GetSearch(std::string_view space,
                                                         std::string_view id) {
  return Timed("GetSearch", [&] { return store_.GetSearch(space, id); });
}
StatusOr<v1::SearchSession> MeteredModelStore::UpdateSearch(std::string_view space,
                                                            const v1::SearchSession& session) {
  return Timed("UpdateSearch", [&] { return store_.UpdateSearch(space, session); });
}
StatusOr<int64_t> MeteredModelStore::CountActiveSearches(std::string_view space) {
  return Timed("CountActiveSearches", [&] { return store_.CountActiveSearches(space); });
}

StatusOr<int> MeteredModelStore::ExpireSearches(
    std::chrono::system_clock::time_point idle_before,
    std::chrono::system_clock::time_point delete_before) {
  return Timed("ExpireSearches", [&] { return store_.ExpireSearches(idle_before, delete_before); });
}
StatusOr<v1::Token> MeteredModelStore::PutToken(const v1::StoredToken& token) {
  return Timed("PutToken", [&] { return store_.PutToken(token); });
}
StatusOr<v1::StoredToken> MeteredModelStore::GetToken(std::string_view id) {
  return Timed("GetToken", [&] { return store_.GetToken(id); });
}
StatusOr<Page<v1::Token>> MeteredModelStore::ListTokens(std::string_view space,
                                                        const PageRequest& page) {
  return Timed("ListTokens", [&] { return store_.ListTokens(space, page); });
}
StatusOr<v1::Token> MeteredModelStore::RevokeToken(std::string_view id) {
  return Timed("RevokeToken", [&] { return store_.RevokeToken(id); });
}
Status MeteredModelStore::CheckIntegrity() { return store_.CheckIntegrity(); }
Status MeteredModelStore::ExportRecords(const std::function<Status(const v1::StoreRecord&)>& sink) {
  return store_.ExportRecords(sink);
}
Status MeteredModelStore::ImportRecords(
    const std::function<StatusOr<std::optional<v1::StoreRecord>>()>& next) {
  return store_.ImportRecords(next);
}

}  // namespace sightline::server
