// PostgresModelStore: access tokens. A token is one row, written at creation
// and once more when it is revoked (under a row lock, so two revocations
// stamp one time).

#include <cstdint>
#include <optional>
#include <string>

#include "storage/page_token.h"
#include "storage/postgres/postgres_model_store.h"
#include "storage/postgres/read_page.h"
#include "storage/postgres/token_rows.h"
#include "storage/records.h"
#include "storage/status_macros.h"
#include "storage/token_rules.h"

namespace sightline::storage::postgres {
namespace {

constexpr std::string_view kListing = "tokens";

// Row `row` of (id, body, ...).
StatusOr<v1::StoredToken> ReadToken(const Result& rows, int row) {
  return ParseToken(rows.Text(row, 0), rows.Bytes(row, 1));
}

}  // namespace

Status InsertTokenRow(Connection& db, const v1::StoredToken& token) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(token));
  Params params;
  params.Text(token.token().id())
      .Text(token.token().namespace_())
      .Int(int64_t{token.token().role()})
      .Int(TimestampToMicros(token.token().created_at()));
  if (token.token().revoked()) {
    params.Int(TimestampToMicros(token.token().revoked_at()));
  } else {
    params.Null();
  }
  const v1::DetectorNoise& noise = token.token().detector_noise();
  if (noise.has_position_m()) {
    params.Double(noise.position_m());
  } else {
    params.Null();
  }
  if (noise.has_angle_deg()) {
    params.Double(noise.angle_deg());
  } else {
    params.Null();
  }
  params.Bytes(body);
  // One statement: a transaction of its own.
  return db
      .Exec(
          "INSERT INTO tokens (id, namespace, role, created_at_us, revoked_at_us,"
          " position_noise_m, angle_noise_deg, body) VALUES ($1, $2, $3, $4, $5, $6, $7, $8)",
          params)
      .status();
}

StatusOr<v1::Token> PostgresModelStore::PutToken(const v1::StoredToken& token) {
  SIGHTLINE_ASSIGN_OR_RETURN(const v1::StoredToken stored, NewToken(token, NowMicros()));
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_RETURN_IF_ERROR(InsertTokenRow(*db, stored));
  return ListedToken(stored);
}

StatusOr<v1::StoredToken> PostgresModelStore::GetToken(std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows, db->Exec("SELECT id, body FROM tokens WHERE id = $1", Params().Text(id)));
  if (rows.rows() == 0) return TokenNotFound(id);
  return ReadToken(rows, 0);
}

StatusOr<Page<v1::Token>> PostgresModelStore::ListTokens(std::string_view space,
                                                         const PageRequest& page) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::optional<int64_t> after,
                             DecodeIntPageToken(kListing, page.page_token));
  const int size = EffectivePageSize(page);
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT id, body, seq FROM tokens WHERE seq > $1 AND ($3 = '' OR namespace = $3) "
               "ORDER BY seq LIMIT $2",
               Params().Int(after.value_or(0)).Int(int64_t{size} + 1).Text(space)));
  return ReadPage<v1::Token>(
      rows, size,
      [](const Result& r, int row) -> StatusOr<v1::Token> {
        SIGHTLINE_ASSIGN_OR_RETURN(const v1::StoredToken token, ReadToken(r, row));
        return ListedToken(token);
      },
      [](const Result& r, int row) { return EncodePageToken(kListing, r.Int(row, 2)); });
}

StatusOr<v1::Token> PostgresModelStore::RevokeToken(std::string_view id) {
  SIGHTLINE_ASSIGN_OR_RETURN(Pool::Lease db, pool_.Acquire());
  Transaction txn(*db);
  SIGHTLINE_RETURN_IF_ERROR(txn.Begin());
  SIGHTLINE_ASSIGN_OR_RETURN(
      const Result rows,
      db->Exec("SELECT id, body FROM tokens WHERE id = $1 FOR UPDATE", Params().Text(id)));
  if (rows.rows() == 0) return TokenNotFound(id);
  SIGHTLINE_ASSIGN_OR_RETURN(v1::StoredToken token, ReadToken(rows, 0));
  if (!MarkRevoked(token, NowMicros())) return ListedToken(token);
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string body, DeterministicBytes(token));
  SIGHTLINE_RETURN_IF_ERROR(
      db->Exec("UPDATE tokens SET revoked_at_us = $2, body = $3 WHERE id = $1",
               Params().Text(id).Int(TimestampToMicros(token.token().revoked_at())).Bytes(body))
          .status());
  SIGHTLINE_RETURN_IF_ERROR(txn.Commit());
  return ListedToken(token);
}

}  // namespace sightline::storage::postgres
