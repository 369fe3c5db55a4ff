#pragma once
// Whether this binary runs under AddressSanitizer, whose own heap and
// quarantine of freed memory make memory figures meaningless.

namespace sightline::testing {

// gcc says __SANITIZE_ADDRESS__; clang 14 only __has_feature.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUnderAsan = true;
#elif defined(__has_feature)
inline constexpr bool kUnderAsan = __has_feature(address_sanitizer);
#else
inline constexpr bool kUnderAsan = false;
#endif

}  // namespace sightline::testing
