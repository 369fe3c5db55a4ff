#include "storage/search_rules.h"

#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage {
namespace {

// Whoever knows a session's id can drive that robot's search.
constexpr int kIdRandomBytes = 16;

}  // namespace

Status SearchNotFound(std::string_view id) { return NotFound("search session", id); }

StatusOr<v1::SearchSession> ParseSearch(std::string_view id, const std::string& bytes) {
  return ParseRecord<v1::SearchSession>("search session", id, bytes);
}

StatusOr<v1::SearchSession> NewSearch(const v1::SearchSession& session, int64_t now_us) {
  v1::SearchSession stored = session;
  SIGHTLINE_ASSIGN_OR_RETURN(*stored.mutable_id(), NewId("search-", kIdRandomBytes));
  stored.set_revision(1);
  *stored.mutable_created_at() = MicrosToTimestamp(now_us);
  *stored.mutable_updated_at() = MicrosToTimestamp(now_us);
  return stored;
}

Status CheckRevision(const v1::SearchSession& update, int64_t stored_revision) {
  if (stored_revision == update.revision()) return Status::Ok();
  return Status(Code::kAborted, "search session " + update.id() + " changed since revision " +
                                    std::to_string(update.revision()) + " (now " +
                                    std::to_string(stored_revision) + "); re-read it and retry");
}

v1::SearchSession Revised(const v1::SearchSession& update, int64_t created_at_us, int64_t now_us) {
  v1::SearchSession stored = update;
  stored.set_revision(update.revision() + 1);
  *stored.mutable_created_at() = MicrosToTimestamp(created_at_us);
  *stored.mutable_updated_at() = MicrosToTimestamp(now_us);
  return stored;
}

void MarkExpired(v1::SearchSession& session) {
  session.set_state(v1::SEARCH_EXPIRED);
  session.set_revision(session.revision() + 1);
}

}  // namespace sightline::storage
