// SqliteModelStore: access tokens. A token is one row, written at creation
// and once more when it is revoked.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "storage/page_token.h"
#include "storage/records.h"
#include "storage/sqlite/connection.h"
#include "storage/sqlite/read_page.h"
#include "storage/sqlite/sqlite_model_store.h"
#include "storage/sqlite/token_rows.h"
#include "storage/status_macros.h"
#include "storage/token_rules.h"

namespace sightline::storage::sqlite {
namespace {

constexpr std::string_view kListing = "tokens";

// A row starting (id, body, ...).
StatusOr<v1::StoredToken> ReadToken(const Statement& row) {
  return ParseToken(row.Text(0), row.Blob(1));
}

}  // namespace

Status InsertTokenRow(Connection& db, const v1::StoredToken& token) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(token));
  Statement insert = db.Prepare(
      "INSERT INTO tokens (id, namespace, role, created_at_us, revoked_at_us, position_noise_m,"
      " angle_noise_deg, body) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  insert.Bind(1, token.token().id())
      .Bind(2, token.token().namespace_())
      .Bind(3, int64_t{token.token().role()})
      .Bind(4, TimestampToMicros(token.token().created_at()));
  if (token.token().revoked()) {
    insert.Bind(5, TimestampToMicros(token.token().revoked_at()));
  } else {
    insert.BindNull(5);
  }
  const v1::DetectorNoise& noise = token.token().detector_noise();
  if (noise.has_position_m()) {
    insert.BindDouble(6, noise.position_m());
  } else {
    insert.BindNull(6);
  }
  if (noise.has_angle_deg()) {
    insert.BindDouble(7, noise.angle_deg());
  } else {
    insert.BindNull(7);
  }
  insert.BindBlob(8, body);
  // One statement: a transaction of its own.
  return insert.Run();
}

StatusOr<v1::Token> SqliteModelStore::PutToken(const v1::StoredToken& token) {
  SIGHTLINE_ASSIGN_OR_RETURN(const v1::StoredToken stored, NewToken(token, NowMicros()));
  std::lock_guard lock(mu_);
  SIGHTLINE_RETURN_IF_ERROR(InsertTokenRow(*db_, stored));
  return ListedToken(stored);
}

StatusOr<v1::StoredToken> SqliteModelStore::GetToken(std::string_view id) {
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare("SELECT id, body FROM tokens WHERE id = ?1");
  query.Bind(1, id);
  SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
  if (!found) return TokenNotFound(id);
  return ReadToken(query);
}

StatusOr<Page<v1::Token>> SqliteModelStore::ListTokens(std::string_view space,
                                                       const PageRequest& page) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> after,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  std::lock_guard lock(mu_);
  Statement query = db_->Prepare(
      "SELECT id, body, seq FROM tokens WHERE seq > ?1 AND (?3 = '' OR namespace = ?3) "
      "ORDER BY seq LIMIT ?2");
  query.Bind(1, after.value_or(0)).Bind(2, int64_t{size} + 1).Bind(3, space);
  return ReadPage<v1::Token>(
      query, size,
      [](const Statement& row) -> StatusOr<v1::Token> {
        SIGHTLINE_ASSIGN_OR_RETURN(const v1::StoredToken token, ReadToken(row));
        return ListedToken(token);
      },
      [](const Statement& row) { return EncodePageToken(kListing, row.Int(2)); });
}

StatusOr<v1::Token> SqliteModelStore::RevokeToken(std::string_view id) {
  std::lock_guard lock(mu_);
  Transaction txn(*db_);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  v1::StoredToken token;
  {
    Statement query = db_->Prepare("SELECT id, body FROM tokens WHERE id = ?1");
    query.Bind(1, id);
    SIGHTLINE_ASSIGN_OR_RETURN(const bool found, query.Step());
    if (!found) return TokenNotFound(id);
    SIGHTLINE_ASSIGN_OR_RETURN(token, ReadToken(query));
  }
  if (!MarkRevoked(token, NowMicros())) return ListedToken(token);
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(token));
  Statement update = db_->Prepare("UPDATE tokens SET revoked_at_us = ?2, body = ?3 WHERE id = ?1");
  update.Bind(1, id).Bind(2, TimestampToMicros(token.token().revoked_at())).BindBlob(3, body);
  SIGHTLINE_RETURN_IF_ERROR(update.Run());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return ListedToken(token);
}

}  // namespace sightline::storage::sqlite
