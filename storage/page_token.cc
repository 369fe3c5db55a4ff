#include "storage/page_token.h"

#include <algorithm>
#include <charconv>

namespace sightline::storage {
namespace {

Status Malformed(std::string_view why) {
  return Status(Code::kInvalidArgument, "page_token: " + std::string(why));
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

int EffectivePageSize(const PageRequest& page) {
  if (page.page_size <= 0) return kDefaultPageSize;
  return std::min(page.page_size, kMaxPageSize);
}

std::string EncodePageToken(std::string_view listing, std::string_view last_key) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string plain = std::string(listing) + ":" + std::string(last_key);
  std::string token;
  token.reserve(2 * plain.size());
  for (unsigned char c : plain) {
    token.push_back(kDigits[c >> 4]);
    token.push_back(kDigits[c & 0xf]);
  }
  return token;
}

std::string EncodePageToken(std::string_view listing, int64_t last_key) {
  return EncodePageToken(listing, std::to_string(last_key));
}

StatusOr<std::optional<std::string>> DecodePageToken(std::string_view listing,
                                                     std::string_view token) {
  if (token.empty()) return std::optional<std::string>();
  if (token.size() % 2 != 0) return Malformed("not a token returned by this listing");
  std::string plain;
  plain.reserve(token.size() / 2);
  for (size_t i = 0; i < token.size(); i += 2) {
    const int high = HexValue(token[i]);
    const int low = HexValue(token[i + 1]);
    if (high < 0 || low < 0) return Malformed("not a token returned by this listing");
    plain.push_back(static_cast<char>(high << 4 | low));
  }
  const std::string prefix = std::string(listing) + ":";
  if (!plain.starts_with(prefix)) return Malformed("token belongs to another listing");
  return std::optional<std::string>(plain.substr(prefix.size()));
}

StatusOr<std::optional<int64_t>> DecodeIntPageToken(std::string_view listing,
                                                    std::string_view token) {
  StatusOr<std::optional<std::string>> key = DecodePageToken(listing, token);
  if (!key.ok()) return key.status();
  if (!key->has_value()) return std::optional<int64_t>();
  const std::string& text = **key;
  int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) {
    return Malformed("not a token returned by this listing");
  }
  return std::optional<int64_t>(value);
}

}  // namespace sightline::storage
