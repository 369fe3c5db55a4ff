// OpenModelStore: the URL decides the backend.

#include <string>

#include "storage/model_store.h"
#include "storage/sqlite/sqlite_model_store.h"

namespace sightline::storage {
namespace {

// `url` with any user:password@ and ?query replaced, so error messages
// (which end up in logs) never carry database credentials.
std::string Redacted(std::string_view url) {
  std::string redacted(url.substr(0, url.find('?')));
  if (redacted.size() < url.size()) redacted += "?***";
  const size_t scheme_end = redacted.find("://");
  if (scheme_end == std::string::npos) return redacted;
  const size_t authority = scheme_end + 3;
  const size_t at = redacted.substr(0, redacted.find_first_of("/#", authority)).rfind('@');
  if (at == std::string::npos || at < authority) return redacted;
  return redacted.replace(authority, at - authority, "***");
}

}  // namespace

StatusOr<std::unique_ptr<ModelStore>> OpenModelStore(std::string_view url) {
  constexpr std::string_view kSqlite = "sqlite://";
  if (url.starts_with(kSqlite)) {
    // sqlite:///abs/path.db leaves "/abs/path.db"; sqlite://rel.db leaves "rel.db".
    const std::string path(url.substr(kSqlite.size()));
    if (path.empty()) {
      return Status(Code::kInvalidArgument, "store URL '" + std::string(url) +
                                                "': no database file (sqlite:///path/file.db)");
    }
    return sqlite::SqliteModelStore::Open(path);
  }
  if (url.starts_with("postgresql://") || url.starts_with("postgres://")) {
    return Status(Code::kInvalidArgument,
                  "store URL '" + Redacted(url) + "': PostgreSQL backend not available yet");
  }
  return Status(Code::kInvalidArgument, "store URL '" + Redacted(url) +
                                            "': unknown scheme (expected sqlite:///path/file.db)");
}

}  // namespace sightline::storage
