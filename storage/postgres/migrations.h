#pragma once
// The PostgreSQL schema, as numbered migrations applied in order on open.
// Replicas starting together serialize on an advisory lock, so each
// migration runs once; each runs in the transaction that records it.

#include <span>
#include <string_view>

#include "storage/postgres/connection.h"
#include "storage/status.h"

namespace sightline::storage::postgres {

struct Migration {
  int version;
  std::string_view description;
  std::string_view sql;
};

std::span<const Migration> Migrations();

// Brings the schema to the newest version. FAILED_PRECONDITION if the
// database's schema is newer than this build's.
Status Migrate(Connection& db);

}  // namespace sightline::storage::postgres
