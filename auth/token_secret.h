#pragma once
// Bearer token secrets: "sl_<id>_<key>", 16 + 64 lower-case hex digits from
// OpenSSL's CSPRNG. The id names the stored token; the key is what proves
// possession, and the store keeps only SHA-256(salt || key). A key has 256
// random bits, so a fast hash is enough: there is nothing to brute-force
// that a slow one would protect.

#include <optional>
#include <string>
#include <string_view>

#include "sightline/v1/admin.pb.h"
#include "sightline/v1/store_export.pb.h"

namespace sightline::auth {

struct IssuedSecret {
  std::string id;          // 16 hex digits
  std::string secret;      // "sl_<id>_<key>": shown once, never stored
  std::string salt;        // 16 random bytes
  std::string key_sha256;  // 32 bytes: SHA-256 of salt followed by the key
};

// A new secret; nullopt only if OpenSSL has no randomness to give.
std::optional<IssuedSecret> IssueSecret();

// What the store keeps of `issued`, for the token `request` asks for.
v1::StoredToken StoredTokenOf(const IssuedSecret& issued, const v1::CreateTokenRequest& request);

struct PresentedSecret {
  std::string id;
  std::string key;
};

// The parts of a presented secret; nullopt unless it has exactly the form
// IssueSecret makes.
std::optional<PresentedSecret> ParseSecret(std::string_view secret);

// Whether `key` hashes with `salt` to `key_sha256`, compared in constant time.
bool KeyMatches(std::string_view key, std::string_view salt, std::string_view key_sha256);

}  // namespace sightline::auth
