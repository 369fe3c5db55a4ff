#pragma once
// The revision rules of search sessions, which every backend applies the
// same way: each rewrite of a session is a compare-and-set on its revision,
// so two replicas serving one robot cannot silently overwrite each other.

#include <cstdint>
#include <string>
#include <string_view>

#include "sightline/v1/search.pb.h"
#include "storage/status.h"

namespace sightline::storage {

Status SearchNotFound(std::string_view id);

// The session stored as `bytes` under `id`; DATA_LOSS if they do not parse.
StatusOr<v1::SearchSession> ParseSearch(std::string_view id, const std::string& bytes);

// What CreateSearch stores: `session` with a new unguessable id, revision 1,
// created and updated at `now_us`.
StatusOr<v1::SearchSession> NewSearch(const v1::SearchSession& session, int64_t now_us);

// ABORTED unless `update` is based on the stored revision.
Status CheckRevision(const v1::SearchSession& update, int64_t stored_revision);

// What UpdateSearch stores for a checked `update`: the next revision, the
// stored creation time, updated at `now_us`.
v1::SearchSession Revised(const v1::SearchSession& update, int64_t created_at_us, int64_t now_us);

// ExpireSearches' change of an idle session: EXPIRED, and a new revision so
// that a replica's write based on the active session is refused; updated_at
// stays, so deletion still counts from the robot's last change.
void MarkExpired(v1::SearchSession& session);

}  // namespace sightline::storage
