#pragma once
// Per-name version counters (model_names, environment_names): the highest
// version ever assigned to a name, so a deleted version's number is never
// handed out again.

#include <cstdint>
#include <string_view>

#include "storage/sqlite/connection.h"
#include "storage/status.h"

namespace sightline::storage::sqlite {

// Counts `name` of namespace `space` up in `counter_table` (a table of this schema, never user
// input: it is spliced into the SQL) and returns the new number, 1 for a
// name it has not seen. Runs inside the caller's transaction, which covers
// counter and row, so a failed insert uses up nothing.
StatusOr<int64_t> NextVersion(Connection& db, std::string_view counter_table,
                              std::string_view space, std::string_view name);

}  // namespace sightline::storage::sqlite
