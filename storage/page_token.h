#pragma once
// Paging rules shared by the backends. A page token is opaque to clients:
// the hex of "<listing>:<last key of the page>", so keyset pagination stays
// stable under concurrent writes and a token from one listing is refused by
// another.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "storage/model_store.h"
#include "storage/status.h"

namespace sightline::storage {

inline constexpr int kDefaultPageSize = 50;
inline constexpr int kMaxPageSize = 1000;

// page.page_size with the default applied and the cap enforced.
int EffectivePageSize(const PageRequest& page);

std::string EncodePageToken(std::string_view listing, std::string_view last_key);
std::string EncodePageToken(std::string_view listing, int64_t last_key);

// The last key carried by `token`; nullopt for an empty token (first page).
// INVALID_ARGUMENT "page_token: ..." if it is malformed or not from `listing`.
StatusOr<std::optional<std::string>> DecodePageToken(std::string_view listing,
                                                     std::string_view token);
StatusOr<std::optional<int64_t>> DecodeIntPageToken(std::string_view listing,
                                                    std::string_view token);

}  // namespace sightline::storage
