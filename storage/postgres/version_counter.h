#pragma once
// Per-name version counters (model_names, environment_names), one per name
// in each namespace: the next number is the highest ever assigned + 1, so
// deleted numbers are never handed out again. The counter row stays locked
// until the caller's transaction ends, which orders concurrent writers of one
// name.

#include <cstdint>
#include <string_view>

#include "storage/postgres/connection.h"
#include "storage/status.h"

namespace sightline::storage::postgres {

// Inside a transaction on `db`: bumps `counter_table`'s row for `name` in
// namespace `space` (creating it at 1) and returns the new number.
StatusOr<int64_t> NextVersion(Connection& db, std::string_view counter_table,
                              std::string_view space, std::string_view name);

}  // namespace sightline::storage::postgres
