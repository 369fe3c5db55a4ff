#include "storage/postgres/version_counter.h"

#include <string>

#include "storage/status_macros.h"

namespace sightline::storage::postgres {

StatusOr<int64_t> NextVersion(Connection& db, std::string_view counter_table,
                              std::string_view space, std::string_view name) {
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result next,
      db.Exec("INSERT INTO " + std::string(counter_table) +
                  " AS c (namespace, name, last_version) VALUES ($1, $2, 1)"
                  " ON CONFLICT (namespace, name) DO UPDATE SET last_version = c.last_version + 1"
                  " RETURNING last_version",
              Params().Text(space).Text(name)));
  if (next.rows() != 1) {
    return Status(Code::kInternal,
                  std::string(counter_table) + " lost the counter of " + std::string(name));
  }
  return next.Int(0, 0);
}

}  // namespace sightline::storage::postgres
