#pragma once
// The rules of stored access tokens, applied the same way by every backend.
// A token row keeps its id, namespace, role and times as columns (for
// listing and for an operator's SELECT) beside the whole StoredToken.

#include <cstdint>
#include <string>
#include <string_view>

#include "sightline/v1/store_export.pb.h"
#include "storage/status.h"

namespace sightline::storage {

Status TokenNotFound(std::string_view id);

// The token stored as `bytes` under `id`; DATA_LOSS if they do not parse.
StatusOr<v1::StoredToken> ParseToken(std::string_view id, const std::string& bytes);

// What PutToken stores: `token` created at `now_us` and not revoked.
// INVALID_ARGUMENT naming the field if the id, the salt or the key hash is
// missing, or the role is unspecified.
StatusOr<v1::StoredToken> NewToken(const v1::StoredToken& token, int64_t now_us);

// RevokeToken's change: revoked at `now_us`. False, and nothing changed, if
// the token was revoked already.
bool MarkRevoked(v1::StoredToken& token, int64_t now_us);

// The token as listed: without salt and key hash.
v1::Token ListedToken(const v1::StoredToken& token);

}  // namespace sightline::storage
