#pragma once
// A ModelStore that times every call of the store it wraps into Metrics
// (sightline_store_duration_seconds). The blocking wait for model changes and
// the whole-store export/import are passed through untimed.

#include "server/metrics.h"
#include "storage/model_store.h"

namespace sightline::server {

class MeteredModelStore final : public storage::ModelStore {
 public:
  MeteredModelStore(storage::ModelStore& store, Metrics& metrics)
      : store_(store), metrics_(metrics) {}

  storage::StatusOr<v1::Demonstration> PutDemonstration(std::string_view space,
                                                        const v1::Demonstration& demo) override;
  storage::StatusOr<v1::Demonstration> GetDemonstration(std::string_view space, std::string_view id,
                                                        bool include_snapshots) override;
  storage::StatusOr<storage::Page<v1::Demonstration>> ListDemonstrations(
      std::string_view space, std::string_view category, const storage::PageRequest& page) override;
  storage::Status DeleteDemonstration(std::string_view space, std::string_view id) override;
  storage::StatusOr<std::vector<v1::Demonstration>> LoadCategory(
      std::string_view space, std::string_view category) override;
  storage::StatusOr<v1::SceneModel> PutModel(std::string_view space,
                                             const v1::SceneModel& model) override;
  storage::StatusOr<v1::SceneModel> GetModel(std::string_view space, std::string_view name,
                                             int64_t version, bool full) override;
  storage::StatusOr<storage::Page<v1::SceneModel>> ListModels(
      std::string_view space, std::string_view name, const storage::PageRequest& page) override;
  storage::StatusOr<int> DeleteModel(std::string_view space, std::string_view name,
                                     int64_t version) override;
  storage::StatusOr<std::map<std::string, int64_t>> LatestModelVersions(
      std::string_view space) override;
  storage::StatusOr<bool> WaitForModelChange(std::chrono::milliseconds timeout) override;
  storage::StatusOr<v1::Job> CreateJob(std::string_view space, const v1::Job& job) override;
  storage::StatusOr<v1::Job> GetJob(std::string_view space, std::string_view id) override;
  storage::StatusOr<storage::Page<v1::Job>> ListJobs(std::string_view space,
                                                     std::string_view category,
                                                     const storage::PageRequest& page) override;
  storage::StatusOr<int64_t> CountUnfinishedJobs(std::string_view space) override;
  storage::StatusOr<std::optional<v1::Job>> ClaimJob(std::string_view worker,
                                                     std::chrono::seconds lease) override;
  storage::Status UpdateJob(std::string_view worker, const v1::Job& job,
                            std::chrono::seconds lease) override;
  storage::StatusOr<v1::SceneModel> CompleteJob(std::string_view worker, const v1::Job& job,
                                                const v1::SceneModel& model) override;
  storage::StatusOr<v1::Job> CancelJob(std::string_view space, std::string_view id) override;
  storage::Status ReleaseJobs(std::string_view worker) override;
  storage::StatusOr<v1::Environment> PutEnvironment(std::string_view space,
                                                    const v1::Environment& environment) override;
  storage::StatusOr<v1::Environment> GetEnvironment(std::string_view space, std::string_view name,
                                                    int64_t version, bool include_cells) override;
  storage::StatusOr<storage::Page<v1::Environment>> ListEnvironments(
      std::string_view space, const storage::PageRequest& page) override;
  storage::StatusOr<int> DeleteEnvironment(std::string_view space, std::string_view name,
                                           int64_t version) override;
  storage::StatusOr<int> PruneEnvironment(std::string_view space, std::string_view name,
                                          int keep) override;
  storage::StatusOr<v1::SearchSession> CreateSearch(std::string_view space,
                                                    const v1::SearchSession& session) override;
  storage::StatusOr<v1::SearchSession> GetSearch(std::string_view space,
                                                 std::string_view id) override;
  storage::StatusOr<v1::SearchSession> UpdateSearch(std::string_view space,
                                                    const v1::SearchSession& session) override;
  storage::StatusOr<int64_t> CountActiveSearches(std::string_view space) override;
  storage::StatusOr<int> ExpireSearches(
      std::chrono::system_clock::time_point idle_before,
      std::chrono::system_clock::time_point delete_before) override;
  storage::StatusOr<v1::Token> PutToken(const v1::StoredToken& token) override;
  storage::StatusOr<v1::StoredToken> GetToken(std::string_view id) override;
  storage::StatusOr<storage::Page<v1::Token>> ListTokens(std::string_view space,
                                                         const storage::PageRequest& page) override;
  storage::StatusOr<v1::Token> RevokeToken(std::string_view id) override;

  storage::Status CheckIntegrity() override;
  storage::Status ExportRecords(
      const std::function<storage::Status(const v1::StoreRecord&)>& sink) override;
  storage::Status ImportRecords(
      const std::function<storage::StatusOr<std::optional<v1::StoreRecord>>()>& next) override;

 private:
  template <typename Call>
  auto Timed(std::string_view operation, Call call);

  storage::ModelStore& store_;
  Metrics& metrics_;
};

}  // namespace sightline::server
