#include "storage/token_rules.h"

#include "storage/records.h"

namespace sightline::storage {

Status TokenNotFound(std::string_view id) { return NotFound("token", id); }

StatusOr<v1::StoredToken> ParseToken(std::string_view id, const std::string& bytes) {
  return ParseRecord<v1::StoredToken>("token", id, bytes);
}

StatusOr<v1::StoredToken> NewToken(const v1::StoredToken& token, int64_t now_us) {
  if (token.token().id().empty()) return Status(Code::kInvalidArgument, "token.id: required");
  if (token.token().role() == v1::ROLE_UNSPECIFIED) {
    return Status(Code::kInvalidArgument, "token.role: required");
  }
  if (token.salt().empty()) return Status(Code::kInvalidArgument, "salt: required");
  if (token.key_sha256().empty()) return Status(Code::kInvalidArgument, "key_sha256: required");
  v1::StoredToken stored = token;
  *stored.mutable_token()->mutable_created_at() = MicrosToTimestamp(now_us);
  stored.mutable_token()->set_revoked(false);
  stored.mutable_token()->clear_revoked_at();
  return stored;
}

bool MarkRevoked(v1::StoredToken& token, int64_t now_us) {
  if (token.token().revoked()) return false;
  token.mutable_token()->set_revoked(true);
  *token.mutable_token()->mutable_revoked_at() = MicrosToTimestamp(now_us);
  return true;
}

v1::Token ListedToken(const v1::StoredToken& token) { return token.token(); }

}  // namespace sightline::storage
