#pragma once
// ModelStore on a PostgreSQL database, for fleets: many sightlined replicas
// share one database. Writes are transactions on pooled connections; rows a
// write depends on are locked (FOR UPDATE, INSERT ... ON CONFLICT), jobs are
// claimed with FOR UPDATE SKIP LOCKED; model writes NOTIFY every replica.

#include <memory>
#include <mutex>
#include <string>

#include "storage/model_store.h"
#include "storage/postgres/pool.h"

namespace sightline::storage::postgres {

class PostgresModelStore final : public ModelStore {
 public:
  // Connects to `conninfo` (a postgresql:// URL; PG* environment variables
  // fill in what it leaves out) and migrates the schema. UNAVAILABLE if the
  // database cannot be reached, FAILED_PRECONDITION if its schema is newer
  // than this build's.
  static StatusOr<std::unique_ptr<ModelStore>> Open(const std::string& conninfo,
                                                    PoolOptions options);

  StatusOr<v1::Demonstration> PutDemonstration(std::string_view space,
                                               const v1::Demonstration& demo) override;
  StatusOr<v1::Demonstration> GetDemonstration(std::string_view space, std::string_view id,
                                               bool include_snapshots) override;
  StatusOr<Page<v1::Demonstration>> ListDemonstrations(std::string_view space,
                                                       std::string_view category,
                                                       const PageRequest& page) override;
  Status DeleteDemonstration(std::string_view space, std::string_view id) override;
  StatusOr<std::vector<v1::Demonstration>> LoadCategory(std::string_view space,
                                                        std::string_view category) override;

  StatusOr<v1::SceneModel> PutModel(std::string_view space, const v1::SceneModel& model) override;
  StatusOr<v1::SceneModel> GetModel(std::string_view space, std::string_view name, int64_t version,
                                    bool full) override;
  StatusOr<Page<v1::SceneModel>> ListModels(std::string_view space, std::string_view name,
                                            const PageRequest& page) override;
  StatusOr<int> DeleteModel(std::string_view space, std::string_view name,
                            int64_t version) override;
  StatusOr<std::map<std::string, int64_t>> LatestModelVersions(std::string_view space) override;
  StatusOr<bool> WaitForModelChange(std::chrono::milliseconds timeout) override;

  StatusOr<v1::Job> CreateJob(std::string_view space, const v1::Job& job) override;
  StatusOr<v1::Job> GetJob(std::string_view space, std::string_view id) override;
  StatusOr<Page<v1::Job>> ListJobs(std::string_view space, std::string_view category,
                                   const PageRequest& page) override;
  StatusOr<int64_t> CountUnfinishedJobs(std::string_view space) override;
  StatusOr<std::optional<v1::Job>> ClaimJob(std::string_view worker,
                                            std::chrono::seconds lease) override;
  Status UpdateJob(std::string_view worker, const v1::Job& job,
                   std::chrono::seconds lease) override;
  StatusOr<v1::SceneModel> CompleteJob(std::string_view worker, const v1::Job& job,
                                       const v1::SceneModel& model) override;
  StatusOr<v1::Job> CancelJob(std::string_view space, std::string_view id) override;
  Status ReleaseJobs(std::string_view worker) override;

  StatusOr<v1::Environment> PutEnvironment(std::string_view space,
                                           const v1::Environment& environment) override;
  StatusOr<v1::Environment> GetEnvironment(std::string_view space, std::string_view name,
                                           int64_t version, bool include_cells) override;
  StatusOr<Page<v1::Environment>> ListEnvironments(std::string_view space,
                                                   const PageRequest& page) override;
  StatusOr<int> DeleteEnvironment(std::string_view space, std::string_view name,
                                  int64_t version) override;
  StatusOr<int> PruneEnvironment(std::string_view space, std::string_view name,
                                 int keep) override;

  StatusOr<v1::SearchSession> CreateSearch(std::string_view space,
                                           const v1::SearchSession& session) override;
  StatusOr<v1::SearchSession> GetSearch(std::string_view space, std::string_view id) override;
  StatusOr<v1::SearchSession> UpdateSearch(std::string_view space,
                                           const v1::SearchSession& session) override;
  StatusOr<int64_t> CountActiveSearches(std::string_view space) override;
  StatusOr<int> ExpireSearches(std::chrono::system_clock::time_point idle_before,
                               std::chrono::system_clock::time_point delete_before) override;

  StatusOr<v1::Token> PutToken(const v1::StoredToken& token) override;
  StatusOr<v1::StoredToken> GetToken(std::string_view id) override;
  StatusOr<Page<v1::Token>> ListTokens(std::string_view space, const PageRequest& page) override;
  StatusOr<v1::Token> RevokeToken(std::string_view id) override;

  Status ExportRecords(const std::function<Status(const v1::StoreRecord&)>& sink) override;
  Status CheckIntegrity() override;
  Status ImportRecords(
      const std::function<StatusOr<std::optional<v1::StoreRecord>>()>& next) override;

 private:
  PostgresModelStore(std::string conninfo, PoolOptions options)
      : conninfo_(conninfo), pool_(std::move(conninfo), options) {}

  // Inside a caller's transaction on `db`: the next version of model.name()
  // in namespace `space` stored, and every replica notified when the
  // transaction commits.
  static StatusOr<v1::SceneModel> InsertModel(Connection& db, std::string_view space,
                                              v1::SceneModel model);

  const std::string conninfo_;
  Pool pool_;
  // The connection that LISTENs for model changes; opened on first wait.
  std::mutex listener_mu_;
  std::unique_ptr<Connection> listener_;  // guarded by listener_mu_
};

}  // namespace sightline::storage::postgres
