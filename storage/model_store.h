#pragma once
// ModelStore: everything Sightline keeps between requests — demonstrations,
// versioned scene models, learning jobs, environments (occupancy maps) and
// search sessions — behind one small interface.
// Backends are chosen by URL (see OpenModelStore). Every write is one
// transaction: a crash leaves either the old or the new state, never a mix.
// Implementations are safe to call from many threads at once.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "sightline/v1/admin.pb.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/search.pb.h"
#include "sightline/v1/store_export.pb.h"
#include "storage/status.h"

namespace sightline::storage {

// A request for one page of a listing. page_size <= 0 means 50; it is capped
// at 1000. page_token is empty for the first page, else a token returned by
// the previous page.
struct PageRequest {
  int page_size = 0;
  std::string page_token = {};  // "= {}" keeps GCC's -Wextra quiet on {.page_size = n}
};

template <typename T>
struct Page {
  std::vector<T> items;
  std::string next_page_token;  // empty on the last page
};

// The namespace of records stored before namespaces existed, and of every
// call while the server runs without auth.
inline constexpr std::string_view kDefaultNamespace = "default";

// Namespaces: every demonstration, model, job, environment and search
// session belongs to one namespace, `space` below ("namespace" is a C++
// keyword), the namespace of the token that made it. A call with `space`
// sees only that namespace's records: another namespace's record is absent
// (NOT_FOUND, the same as a record that never existed), names and versions
// are counted per namespace, and an idempotency key is looked up in the
// namespace only. Records returned carry their namespace. An empty `space`
// is INVALID_ARGUMENT. Calls without `space` work on the whole store: the
// job queue (a worker learns for every namespace; the job it claims names
// its namespace), session expiry, tokens, export and import.
class ModelStore {
 public:
  virtual ~ModelStore() = default;

  // --- Demonstrations ---------------------------------------------------
  // Stores `demo` (category, source, idempotency_key, object_types and
  // snapshots) as a new demonstration and returns it with id, created_at,
  // snapshot_count, object_count and sha256 filled and snapshots cleared.
  // With a non-empty idempotency key that is already stored, the upload must
  // repeat the whole stored one: the same category, source, object_types
  // (equal messages in the same order) and snapshots (equal sha256). Then the
  // stored demonstration is returned and nothing is written; if any of them
  // differs, ALREADY_EXISTS naming the differing fields.
  virtual StatusOr<v1::Demonstration> PutDemonstration(std::string_view space,
                                                       const v1::Demonstration& demo) = 0;

  // NOT_FOUND if no demonstration has this id. Snapshots only if asked for;
  // DATA_LOSS if they then fail their checksum.
  virtual StatusOr<v1::Demonstration> GetDemonstration(std::string_view space, std::string_view id,
                                                       bool include_snapshots) = 0;

  // Demonstrations (without snapshots), oldest first; all categories when
  // `category` is empty.
  virtual StatusOr<Page<v1::Demonstration>> ListDemonstrations(std::string_view space,
                                                               std::string_view category,
                                                               const PageRequest& page) = 0;

  // NOT_FOUND if no demonstration has this id.
  virtual Status DeleteDemonstration(std::string_view space, std::string_view id) = 0;

  // Every demonstration of `category` with its snapshots, oldest first; an
  // empty vector if there is none. DATA_LOSS if any fails its checksum.
  virtual StatusOr<std::vector<v1::Demonstration>> LoadCategory(std::string_view space,
                                                                std::string_view category) = 0;

  // --- Models -----------------------------------------------------------
  // Writes `model` as the next version of model.name() and returns it with
  // version, created_at and sha256 set (full view); the values passed in for
  // those are ignored. INVALID_ARGUMENT if the name is empty.
  // Versions of a name only grow; deleted numbers are never handed out
  // again: after deleting the newest version, or all of them, the next put
  // gets the number after the highest ever assigned, so a client that pinned
  // a version never silently gets other content under that number. The next
  // version is therefore not always the newest stored one + 1.
  virtual StatusOr<v1::SceneModel> PutModel(std::string_view space,
                                            const v1::SceneModel& model) = 0;

  // The given version, or the newest for version 0; NOT_FOUND if absent,
  // DATA_LOSS if the stored bytes fail their checksum, INVALID_ARGUMENT for a
  // negative version (also in DeleteModel). `full` = false clears
  // the stored relation poses (the BASIC view).
  virtual StatusOr<v1::SceneModel> GetModel(std::string_view space, std::string_view name,
                                            int64_t version, bool full) = 0;

  // BASIC views ordered by name; the newest version of every model when
  // `name` is empty, else every version of that model, newest first. A
  // version whose record fails its checksum is listed with only its name,
  // version and creation time, and `damage` set.
  virtual StatusOr<Page<v1::SceneModel>> ListModels(std::string_view space, std::string_view name,
                                                    const PageRequest& page) = 0;

  // Deletes one version, or all versions for version 0. Returns how many
  // were deleted; NOT_FOUND if none matched. The deleted numbers stay used
  // up (see PutModel).
  virtual StatusOr<int> DeleteModel(std::string_view space, std::string_view name,
                                    int64_t version) = 0;

  // Newest version per model name: a cheap query for cache invalidation.
  virtual StatusOr<std::map<std::string, int64_t>> LatestModelVersions(std::string_view space) = 0;

  // Waits up to `timeout` for a model version to be written or deleted
  // through any handle on this store, in any process. True if one may have
  // been (spurious wake-ups allowed: after a lost connection, say), false
  // when the time ran out. A backend that cannot be told (SQLite) waits out
  // the timeout and returns false; readers then rely on polling
  // LatestModelVersions.
  virtual StatusOr<bool> WaitForModelChange(std::chrono::milliseconds timeout) {
    std::this_thread::sleep_for(timeout);
    return false;
  }

  // --- Learning jobs ----------------------------------------------------
  // Stores a new job (request and category from `job`; the category falls
  // back to request.category) in state QUEUED and returns it with id and
  // created_at set.
  virtual StatusOr<v1::Job> CreateJob(std::string_view space, const v1::Job& job) = 0;

  // NOT_FOUND if no job has this id.
  virtual StatusOr<v1::Job> GetJob(std::string_view space, std::string_view id) = 0;

  // Newest first; all categories when `category` is empty.
  virtual StatusOr<Page<v1::Job>> ListJobs(std::string_view space, std::string_view category,
                                           const PageRequest& page) = 0;

  // How many jobs of `space` are QUEUED or RUNNING; with an empty `space`,
  // of every namespace.
  virtual StatusOr<int64_t> CountUnfinishedJobs(std::string_view space) = 0;

  // Claims a QUEUED job, or a RUNNING one whose lease has expired (its
  // worker died), for `worker`: the oldest of the namespace whose last claim
  // is the longest ago (namespaces take turns, so a long queue of one delays
  // another's jobs by at most one job per worker). Sets it RUNNING with a
  // lease until now + lease, started_at now and progress cleared (a
  // taken-over job starts over). Returns nullopt when there is nothing to
  // do. INVALID_ARGUMENT for an empty worker or a lease outside [0 s, 7 days].
  virtual StatusOr<std::optional<v1::Job>> ClaimJob(std::string_view worker,
                                                    std::chrono::seconds lease) = 0;

  // Writes progress of a job this worker holds and extends its lease; with
  // job.state FAILED also error_code/error_message, finishing the job. Other
  // states are INVALID_ARGUMENT. NOT_FOUND if no job has job.id();
  // FAILED_PRECONDITION if the job is no longer held by `worker` (cancelled,
  // or taken over after the lease ran out).
  virtual Status UpdateJob(std::string_view worker, const v1::Job& job,
                           std::chrono::seconds lease) = 0;

  // In one transaction: stores `model` (job_id set to the job's) as the next
  // version in the job's namespace and marks the job SUCCEEDED with that version, job.progress and
  // job.summary (the model's summary if the job has none). Returns the model.
  // FAILED_PRECONDITION (and no model written) if the job is no longer held
  // by `worker`.
  virtual StatusOr<v1::SceneModel> CompleteJob(std::string_view worker, const v1::Job& job,
                                               const v1::SceneModel& model) = 0;

  // Marks a QUEUED or RUNNING job CANCELLED; a finished job is returned
  // unchanged. NOT_FOUND if no job has this id.
  virtual StatusOr<v1::Job> CancelJob(std::string_view space, std::string_view id) = 0;

  // Puts jobs held by `worker` back to QUEUED (graceful shutdown: another
  // start resumes them). INVALID_ARGUMENT for an empty worker.
  virtual Status ReleaseJobs(std::string_view worker) = 0;

  // --- Environments -----------------------------------------------------
  // Writes `environment` (name, map) as the next version of its name and
  // returns it with version, created_at and sha256 (of the serialized map)
  // set and the map's cells cleared; the values passed in for those are
  // ignored. Versions are never reused, as for models, and are counted
  // separately from them. INVALID_ARGUMENT if the name is empty.
  virtual StatusOr<v1::Environment> PutEnvironment(std::string_view space,
                                                   const v1::Environment& environment) = 0;

  // The given version, or the newest for version 0; the map's cells only if
  // asked for, DATA_LOSS if they then fail their checksum (without cells the
  // map's width, height, resolution and origin are read, the cells are not
  // touched). NOT_FOUND if absent, INVALID_ARGUMENT for a negative version
  // (also in Delete).
  virtual StatusOr<v1::Environment> GetEnvironment(std::string_view space, std::string_view name,
                                                   int64_t version, bool include_cells) = 0;

  // The newest version of every environment, by name, without cells.
  virtual StatusOr<Page<v1::Environment>> ListEnvironments(std::string_view space,
                                                           const PageRequest& page) = 0;

  // Deletes one version, or all for version 0; returns how many. NOT_FOUND
  // if none matched. The deleted numbers stay used up.
  virtual StatusOr<int> DeleteEnvironment(std::string_view space, std::string_view name,
                                          int64_t version) = 0;

  // Deletes the versions of environment `name` older than its newest `keep`
  // (at least 1), but not one an ACTIVE search session was started on;
  // returns how many went.
  virtual StatusOr<int> PruneEnvironment(std::string_view space, std::string_view name,
                                         int keep) = 0;

  // --- Search sessions --------------------------------------------------
  // Stores `session` (its state as given) as a new session and returns it
  // with id (random, unguessable), revision 1, created_at and updated_at
  // set; the values passed in for those are ignored.
  virtual StatusOr<v1::SearchSession> CreateSearch(std::string_view space,
                                                   const v1::SearchSession& session) = 0;

  // NOT_FOUND if no session has this id, DATA_LOSS if its stored record is
  // unreadable.
  virtual StatusOr<v1::SearchSession> GetSearch(std::string_view space, std::string_view id) = 0;

  // Replaces the session with id session.id() if its stored revision is
  // still session.revision(); returns it with the revision incremented,
  // updated_at now and created_at the stored one. NOT_FOUND if absent;
  // ABORTED, and nothing written, if it was changed since (the caller
  // re-reads and retries).
  virtual StatusOr<v1::SearchSession> UpdateSearch(std::string_view space,
                                                   const v1::SearchSession& session) = 0;

  // How many sessions of `space` are ACTIVE; with an empty `space`, of every
  // namespace. Sessions idle past their timeout count until ExpireSearches
  // marks them.
  virtual StatusOr<int64_t> CountActiveSearches(std::string_view space) = 0;

  // Marks every ACTIVE session last updated before `idle_before` EXPIRED and
  // deletes sessions of any state last updated before `delete_before`.
  // Expiring increments the revision (a write based on the active session is
  // then ABORTED) but keeps updated_at, so deletion counts from the last
  // UpdateSearch. Returns how many were expired, not counting sessions this
  // call deleted. DATA_LOSS, and nothing changed, if an idle session's
  // stored record is unreadable.
  virtual StatusOr<int> ExpireSearches(std::chrono::system_clock::time_point idle_before,
                                       std::chrono::system_clock::time_point delete_before) = 0;

  // --- Access tokens ----------------------------------------------------
  // Stores a new token as given (its id is part of its secret, so the caller
  // chooses it; created_at is set here and returned). ALREADY_EXISTS if the
  // id is taken, INVALID_ARGUMENT without id, salt or key hash.
  virtual StatusOr<v1::Token> PutToken(const v1::StoredToken& token) = 0;

  // The stored token with its salt and key hash, revoked ones too. NOT_FOUND
  // if no token has this id, DATA_LOSS if its row is unreadable.
  virtual StatusOr<v1::StoredToken> GetToken(std::string_view id) = 0;

  // Tokens (without salt and hash) of namespace `space`, or of every
  // namespace if `space` is empty; oldest first, revoked ones included.
  virtual StatusOr<Page<v1::Token>> ListTokens(std::string_view space, const PageRequest& page) = 0;

  // Marks the token revoked at now and returns it; a revoked token is
  // returned unchanged. NOT_FOUND if no token has this id.
  virtual StatusOr<v1::Token> RevokeToken(std::string_view id) = 0;

  // --- Whole store: export and import (sightline admin export|import) ----
  // Passes every record of the store to `sink`, in the order of
  // sightline/v1/store_export.proto (without header and trailer, which are
  // the file's): demonstrations with snapshots by upload, models in full by
  // namespace, name and version, model counters, jobs by creation,
  // environments with cells by namespace, name and version, environment
  // counters, search sessions by id, tokens by creation. Every record names
  // its namespace.
  // Read in one transaction, so the records are one consistent state.
  // Returns the first error of `sink`, or DATA_LOSS if a stored record
  // fails its checksum.
  virtual Status ExportRecords(const std::function<Status(const v1::StoreRecord&)>& sink) = 0;

  // The backend's own check of its files, below the records: SQLite's
  // integrity_check and foreign_key_check (DATA_LOSS naming what they
  // report). PostgreSQL has no such check without extensions and keeps its
  // pages consistent through its write-ahead log: OK if it answers.
  // CheckStore (storage/store_check.h) adds the checks of every record.
  virtual Status CheckIntegrity() = 0;

  // Writes the records `next` yields (nullopt after the last) into this
  // store, keeping ids, versions, counters, revisions and timestamps, in
  // one transaction: an error of `next` or of any record (CheckImportRecord;
  // ALREADY_EXISTS for a duplicate) leaves the store as it was. The store
  // must be empty (FAILED_PRECONDITION otherwise): imports never merge.
  virtual Status ImportRecords(
      const std::function<StatusOr<std::optional<v1::StoreRecord>>()>& next) = 0;
};

// How a networked backend connects; the SQLite backend ignores it.
struct StoreOptions {
  int pool_size = 4;                  // connections per process
  int statement_timeout_ms = 30'000;  // every statement, 0 = none
};

// Opens the store named by `url`:
//   sqlite:///absolute/path.db   (sqlite://relative/path.db also accepted)
//   postgresql://user@host:port/database?sslmode=...  (postgres:// too; the
//     standard PG* environment variables fill in what the URL leaves out)
// creating the database (SQLite) and running schema migrations as needed.
// INVALID_ARGUMENT for an unknown scheme, UNAVAILABLE if it cannot be
// opened, FAILED_PRECONDITION if its schema is newer than this build.
StatusOr<std::unique_ptr<ModelStore>> OpenModelStore(std::string_view url,
                                                     const StoreOptions& options = {});

// `url` with any user:password@ and ?query replaced by ***, for logs and
// error messages, which must never carry database credentials.
std::string RedactedStoreUrl(std::string_view url);

// The database file of a sqlite:// URL (as given: absolute or relative);
// empty for any other URL.
std::string SqliteFile(std::string_view url);

}  // namespace sightline::storage
