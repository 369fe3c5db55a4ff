// SqliteModelStore: search sessions. A session is one row, rewritten whole on
// every change; its revision turns each rewrite into a compare-and-set, so
// two replicas serving one robot cannot silently overwrite each other.

#include <string>
#include <utility>
#include <vector>

#include "storage/records.h"
#include "storage/search_rules.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/status_macros.h"

namespace sightline::storage::sqlite {
namespace {

// A row starting (id, body, namespace, ...).
StatusOr<v1::SearchSession> ReadSearch(const Statement& row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession session, ParseSearch(row.Text(0), row.Blob(1)));
  session.set_namespace_(row.Text(2));
  return session;
}

}  // namespace

Status SqliteModelStore::WriteSearchLocked(const v1::SearchSession& session) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(session));
  Statement update = db_->Prepare(
      "UPDATE search_sessions SET revision = ?2, state = ?3, updated_at_us = ?4, body = ?5"
      " WHERE id = ?1");
  update.Bind(1, session.id())
      .Bind(2, session.revision())
      .Bind(3, int64_t{session.state()})
      .Bind(4, TimestampToMicros(session.updated_at()))
      .BindBlob(5, body);
  return update.Run();
}

StatusOr<v1::SearchSession> SqliteModelStore::CreateSearch(std::string_view space,
                                                           const v1::SearchSession& session) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  const int64_t now = NowMicros();
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession stored, NewSearch(session, now));
  stored.set_namespace_(std::string(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(stored));

  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  Statement insert = db_->Prepare(
      "INSERT INTO search_sessions (id, revision, state, created_at_us, updated_at_us, body,"
      " namespace, environment, environment_version) VALUES (?1, ?2, ?3, ?4, ?4, ?5, ?6, ?7, ?8)");
  insert.Bind(1, stored.id())
      .Bind(2, stored.revision())
      .Bind(3, int64_t{stored.state()})
      .Bind(4, now)
      .BindBlob(5, body)
      .Bind(6, space)
      .Bind(7, stored.environment())
      .Bind(8, stored.environment_version());
  SIGHTLINE_RETURN_IF_ERROR(insert.Run());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<v1::SearchSession> SqliteModelStore::GetSearch(std::string_view space,
                                                        std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      "SELECT id, body, namespace FROM search_sessions WHERE id = ?1 AND namespace = ?2");
  query.Bind(1, id).Bind(2, space);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return SearchNotFound(id);
  return ReadSearch(query);
}

StatusOr<v1::SearchSession> SqliteModelStore::UpdateSearch(std::string_view space,
                                                           const v1::SearchSession& session) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  std::lock_guard lock(mu_);
  // BEGIN IMMEDIATE holds the write lock from the revision check to the
  // write, so no other handle can slip a write in between.
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  int64_t created_at_us = 0;
  {
    Statement query = db_->Prepare(
        "SELECT revision, created_at_us FROM search_sessions"
        " WHERE id = ?1 AND namespace = ?2");
    query.Bind(1, session.id()).Bind(2, space);
    SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
    if (!found) return SearchNotFound(session.id());
    SIGHTLINE_RETURN_IF_ERROR(CheckRevision(session, query.Int(0)));
    created_at_us = query.Int(1);
  }
  v1::SearchSession stored = Revised(session, created_at_us, NowMicros());
  stored.set_namespace_(std::string(space));
  SIGHTLINE_RETURN_IF_ERROR(WriteSearchLocked(stored));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<int64_t> SqliteModelStore::CountActiveSearches(std::string_view space) {
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      space.empty() ? "SELECT COUNT(*) FROM search_sessions WHERE state = ?1"
                    : "SELECT COUNT(*) FROM search_sessions WHERE state = ?1 AND namespace = ?2");
  query.Bind(1, int64_t{v1::SEARCH_ACTIVE});
  if (!space.empty()) query.Bind(2, space);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  return found ? query.Int(0) : 0;
}

StatusOr<int> SqliteModelStore::ExpireSearches(
    std::chrono::system_clock::time_point idle_before,
    std::chrono::system_clock::time_point delete_before) {
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  // Deleted first, so a session about to go is not rewritten and counted.
  {
    Statement remove = db_->Prepare("DELETE FROM search_sessions WHERE updated_at_us < ?1");
    remove.Bind(1, ToMicros(delete_before));
    SIGHTLINE_RETURN_IF_ERROR(remove.Run());
  }
  std::vector<v1::SearchSession> idle;
  {
    Statement query = db_->Prepare(
        "SELECT id, body, namespace FROM search_sessions"
        " WHERE state = ?1 AND updated_at_us < ?2");
    query.Bind(1, int64_t{v1::SEARCH_ACTIVE}).Bind(2, ToMicros(idle_before));
    while (true) {
      SIGHTLINE_ASSIGN_OR_RETURN(const bool row, query.Step());
      if (!row) break;
      SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession session, ReadSearch(query));
      idle.push_back(std::move(session));
    }
  }
  for (v1::SearchSession& session : idle) {
    MarkExpired(session);
    SIGHTLINE_RETURN_IF_ERROR(WriteSearchLocked(session));
  }
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return static_cast<int>(idle.size());
}

}  // namespace sightline::storage::sqlite
