#pragma once
// The SQLite schema as an ordered list of versions. Each open brings the
// database up to the newest one; applied versions are recorded in the
// schema_version table and never run again.

#include <span>
#include <string_view>

#include "storage/sqlite/connection.h"
#include "storage/status.h"

namespace sightline::storage::sqlite {

struct Migration {
  int version;  // 1, 2, 3, ... without gaps
  std::string_view description;
  std::string_view sql;
};

// Every schema version, oldest first. Append new versions; never edit one
// that has been released, since databases out there already ran it.
std::span<const Migration> Migrations();

// Applies the versions `db` has not seen, all in one transaction, so a
// failure leaves the schema as it was. FAILED_PRECONDITION if the database
// was written by a newer Sightline (its schema version is unknown here).
Status Migrate(Connection& db);

}  // namespace sightline::storage::sqlite
