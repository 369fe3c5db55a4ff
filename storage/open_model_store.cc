// OpenModelStore: the URL decides the backend.

#include <string>

#include "storage/model_store.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/sqlite/sqlite_model_store.h"

namespace sightline::storage {

std::string RedactedStoreUrl(std::string_view url) {
  std::string redacted(url.substr(0, url.find('?')));
  if (redacted.size() < url.size()) redacted += "?***";
  const size_t scheme_end = redacted.find("://");
  if (scheme_end == std::string::npos) return redacted;
  const size_t authority = scheme_end + 3;
  const size_t at = redacted.substr(0, redacted.find_first_of("/#", authority)).rfind('@');
  if (at == std::string::npos || at < authority) return redacted;
  return redacted.replace(authority, at - authority, "***");
}

std::string SqliteFile(std::string_view url) {
  constexpr std::string_view kSqlite = "sqlite://";
  // sqlite:///abs/path.db leaves "/abs/path.db"; sqlite://rel.db leaves "rel.db".
  return url.starts_with(kSqlite) ? std::string(url.substr(kSqlite.size())) : std::string();
}

StatusOr<std::unique_ptr<ModelStore>> OpenModelStore(std::string_view url,
                                                     const StoreOptions& options) {
  if (url.starts_with("sqlite://")) {
    const std::string path = SqliteFile(url);
    if (path.empty()) {
      return Status(Code::kInvalidArgument, "store URL '" + std::string(url) +
                                                "': no database file (sqlite:///path/file.db)");
    }
    return sqlite::SqliteModelStore::Open(path);
  }
  if (url.starts_with("postgresql://") || url.starts_with("postgres://")) {
    if (options.pool_size < 1) {
      return Status(Code::kInvalidArgument, "store pool size: must be at least 1");
    }
    auto store = postgres::PostgresModelStore::Open(
        std::string(url),
        postgres::PoolOptions{.size = options.pool_size,
                              .statement_timeout_ms = options.statement_timeout_ms});
    if (!store.ok()) {
      return Status(store.status().code(),
                    "store URL '" + RedactedStoreUrl(url) + "': " + store.status().message());
    }
    return store;
  }
  return Status(Code::kInvalidArgument,
                "store URL '" + RedactedStoreUrl(url) +
                    "': unknown scheme (expected sqlite:///path/file.db or postgresql://...)");
}

}  // namespace sightline::storage
