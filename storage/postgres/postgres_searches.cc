// PostgresModelStore: search sessions. A session is one row, rewritten whole
// on every change; its revision turns each rewrite into a compare-and-set, so
// two replicas serving one robot cannot silently overwrite each other. A
// rewrite locks the row (FOR UPDATE) before comparing the revision.

#include <string>
#include <utility>
#include <vector>

#include "storage/postgres/postgres_model_store.h"
#include "storage/records.h"
#include "storage/search_rules.h"
#include "storage/status_macros.h"

namespace sightline::storage::postgres {
namespace {

// Key of the advisory lock ExpireSearches holds, "sightexp" in ASCII: one
// sweep at a time across the replicas, so two sweeps with different cut-offs
// never lock the same rows in opposite orders (a deadlock).
constexpr int64_t kExpiryLock = 0x7369676874'657870LL;

// Row `row` of (id, body, namespace, ...). The namespace is the column's: a
// session stored before namespaces does not name it in its body.
StatusOr<v1::SearchSession> ReadSearch(const Result& rows, int row) {
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession session,
                             ParseSearch(rows.Text(row, 0), rows.Bytes(row, 1)));
  session.set_namespace_(rows.Text(row, 2));
  return session;
}

// Rewrites the session's row, columns and body from `session`.
Status WriteSearch(Connection& db, const v1::SearchSession& session) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(session));
  return db
      .Exec(
          "UPDATE search_sessions SET revision = $2, state = $3, updated_at_us = $4, body = $5"
          " WHERE id = $1",
          Params()
              .Text(session.id())
              .Int(session.revision())
              .Int(int64_t{session.state()})
              .Int(TimestampToMicros(session.updated_at()))
              .Bytes(body))
      .status();
}

}  // namespace

StatusOr<v1::SearchSession> PostgresModelStore::CreateSearch(std::string_view space,
                                                             const v1::SearchSession& session) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  const int64_t now = NowMicros();
  SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession stored, NewSearch(session, now));
  stored.set_namespace_(std::string(space));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(stored));

  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  // One statement: a transaction of its own.
  SIGHTLINE_RETURN_IF_ERROR(
      db->Exec("INSERT INTO search_sessions (id, namespace, revision, state, created_at_us,"
               " updated_at_us, body, environment, environment_version)"
               " VALUES ($1, $2, $3, $4, $5, $5, $6, $7, $8)",
               Params()
                   .Text(stored.id())
                   .Text(space)
                   .Int(stored.revision())
                   .Int(int64_t{stored.state()})
                   .Int(now)
                   .Bytes(body)
                   .Text(stored.environment())
                   .Int(stored.environment_version()))
          .status());
  return stored;
}

StatusOr<v1::SearchSession> PostgresModelStore::GetSearch(std::string_view space,
                                                          std::string_view id) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT id, body, namespace FROM search_sessions WHERE id = $1 AND namespace = $2",
               Params().Text(id).Text(space)));
  if (rows.rows() == 0) return SearchNotFound(id);
  return ReadSearch(rows, 0);
}

StatusOr<v1::SearchSession> PostgresModelStore::UpdateSearch(std::string_view space,
                                                             const v1::SearchSession& session) {
  SIGHTLINE_RETURN_IF_ERROR(CheckNamespace(space));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  // The row lock holds from the revision check to the commit: a concurrent
  // update of the same revision waits here, then sees the new revision.
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  int64_t created_at_us = 0;
  {
    SIGHTLINE_ASSIGN_OR_RETURN(const Result rows,
                               db->Exec("SELECT revision, created_at_us FROM search_sessions"
                                        " WHERE id = $1 AND namespace = $2 FOR UPDATE",
                                        Params().Text(session.id()).Text(space)));
    if (rows.rows() == 0) return SearchNotFound(session.id());
    SIGHTLINE_RETURN_IF_ERROR(CheckRevision(session, rows.Int(0, 0)));
    created_at_us = rows.Int(0, 1);
  }
  v1::SearchSession stored = Revised(session, created_at_us, NowMicros());
  stored.set_namespace_(std::string(space));  // whatever the caller's copy says
  SIGHTLINE_RETURN_IF_ERROR(WriteSearch(*db, stored));
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return stored;
}

StatusOr<int64_t> PostgresModelStore::CountActiveSearches(std::string_view space) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      space.empty()
          ? db->Exec("SELECT COUNT(*) FROM search_sessions WHERE state = $1",
                     Params().Int(int64_t{v1::SEARCH_ACTIVE}))
          : db->Exec("SELECT COUNT(*) FROM search_sessions WHERE state = $1 AND namespace = $2",
                     Params().Int(int64_t{v1::SEARCH_ACTIVE}).Text(space)));
  return rows.Int(0, 0);
}

StatusOr<int> PostgresModelStore::ExpireSearches(
    std::chrono::system_clock::time_point idle_before,
    std::chrono::system_clock::time_point delete_before) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_RETURN_IF_ERROR(
      db->Exec("SELECT pg_advisory_xact_lock($1)", Params().Int(kExpiryLock)).status());
  // Deleted first, so a session about to go is not rewritten and counted.
  SIGHTLINE_RETURN_IF_ERROR(db->Exec("DELETE FROM search_sessions WHERE updated_at_us < $1",
                                     Params().Int(ToMicros(delete_before)))
                                .status());
  std::vector<v1::SearchSession> idle;
  {
    // Locked, so an UpdateSearch committed meanwhile is not overwritten: its
    // row is re-checked, and is no longer idle.
    SIGHTLINE_ASSIGN_OR_RETURN(
        const Result rows,
        db->Exec("SELECT id, body, namespace FROM search_sessions"
                 " WHERE state = $1 AND updated_at_us < $2"
                 " ORDER BY id FOR UPDATE",
                 Params().Int(int64_t{v1::SEARCH_ACTIVE}).Int(ToMicros(idle_before))));
    for (int row = 0; row < rows.rows(); ++row) {
      SIGHTLINE_ASSIGN_OR_RETURN(v1::SearchSession session, ReadSearch(rows, row));
      idle.push_back(std::move(session));
    }
  }
  for (v1::SearchSession& session : idle) {
    MarkExpired(session);
    SIGHTLINE_RETURN_IF_ERROR(WriteSearch(*db, session));
  }
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return static_cast<int>(idle.size());
}

}  // namespace sightline::storage::postgres
