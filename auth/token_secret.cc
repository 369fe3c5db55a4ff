#include "auth/token_secret.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <algorithm>
#include <array>

namespace sightline::auth {
namespace {

constexpr std::string_view kPrefix = "sl_";
constexpr std::size_t kIdBytes = 8;
constexpr std::size_t kKeyBytes = 32;
constexpr std::size_t kSaltBytes = 16;

std::optional<std::string> RandomBytes(std::size_t count) {
  std::string bytes(count, '\0');
  if (RAND_bytes(reinterpret_cast<unsigned char*>(bytes.data()), static_cast<int>(count)) != 1) {
    return std::nullopt;
  }
  return bytes;
}

std::string Hex(std::string_view bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * bytes.size());
  for (const char c : bytes) {
    const auto byte = static_cast<unsigned char>(c);
    hex.push_back(kDigits[byte >> 4]);
    hex.push_back(kDigits[byte & 0xf]);
  }
  return hex;
}

bool IsLowerHex(std::string_view text) {
  return std::all_of(text.begin(), text.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

// SHA-256 of salt || key; empty only if OpenSSL fails, which matches nothing.
std::string KeySha256(std::string_view key, std::string_view salt) {
  std::string input;
  input.reserve(salt.size() + key.size());
  input.append(salt).append(key);
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int size = 0;
  if (EVP_Digest(input.data(), input.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1) {
    return {};
  }
  return std::string(reinterpret_cast<const char*>(digest.data()), size);
}

}  // namespace

std::optional<IssuedSecret> IssueSecret() {
  const std::optional<std::string> id = RandomBytes(kIdBytes);
  const std::optional<std::string> key = RandomBytes(kKeyBytes);
  const std::optional<std::string> salt = RandomBytes(kSaltBytes);
  if (!id || !key || !salt) return std::nullopt;
  IssuedSecret issued;
  issued.id = Hex(*id);
  const std::string key_hex = Hex(*key);
  issued.secret = std::string(kPrefix) + issued.id + "_" + key_hex;
  issued.salt = *salt;
  issued.key_sha256 = KeySha256(key_hex, issued.salt);
  if (issued.key_sha256.empty()) return std::nullopt;
  return issued;
}

v1::StoredToken StoredTokenOf(const IssuedSecret& issued, const v1::CreateTokenRequest& request) {
  v1::StoredToken token;
  token.mutable_token()->set_id(issued.id);
  token.mutable_token()->set_role(request.role());
  token.mutable_token()->set_namespace_(request.namespace_());
  token.mutable_token()->set_description(request.description());
  if (request.has_detector_noise())
    *token.mutable_token()->mutable_detector_noise() = request.detector_noise();
  token.set_salt(issued.salt);
  token.set_key_sha256(issued.key_sha256);
  return token;
}

std::optional<PresentedSecret> ParseSecret(std::string_view secret) {
  constexpr std::size_t kIdDigits = 2 * kIdBytes;
  constexpr std::size_t kKeyDigits = 2 * kKeyBytes;
  if (secret.size() != kPrefix.size() + kIdDigits + 1 + kKeyDigits) return std::nullopt;
  if (!secret.starts_with(kPrefix)) return std::nullopt;
  const std::string_view id = secret.substr(kPrefix.size(), kIdDigits);
  if (secret[kPrefix.size() + kIdDigits] != '_') return std::nullopt;
  const std::string_view key = secret.substr(kPrefix.size() + kIdDigits + 1);
  if (!IsLowerHex(id) || !IsLowerHex(key)) return std::nullopt;
  return PresentedSecret{std::string(id), std::string(key)};
}

bool KeyMatches(std::string_view key, std::string_view salt, std::string_view key_sha256) {
  const std::string computed = KeySha256(key, salt);
  return !computed.empty() && key_sha256.size() == computed.size() &&
         CRYPTO_memcmp(computed.data(), key_sha256.data(), computed.size()) == 0;
}

}  // namespace sightline::auth
