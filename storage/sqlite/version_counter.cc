#include "storage/sqlite/version_counter.h"

#include <string>

#include "storage/status_macros.h"

namespace sightline::storage::sqlite {

StatusOr<int64_t> NextVersion(Connection& db, std::string_view counter_table,
                              std::string_view space, std::string_view name) {
  const std::string table(counter_table);
  {
    Statement bump =
        db.Prepare("INSERT INTO " + table +
                   " (namespace, name, last_version) VALUES (?1, ?2, 1)"
                   " ON CONFLICT (namespace, name) DO UPDATE SET last_version = last_version + 1");
    bump.Bind(1, space).Bind(2, name);
    SIGHTLINE_RETURN_IF_ERROR(bump.Run());
  }
  Statement next =
      db.Prepare("SELECT last_version FROM " + table + " WHERE namespace = ?1 AND name = ?2");
  next.Bind(1, space).Bind(2, name);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool row, next.Step());
  if (!row) return Status(Code::kInternal, table + " lost the counter of " + std::string(name));
  return next.Int(0);
}

}  // namespace sightline::storage::sqlite
