#pragma once
// Checks of numeric command-line values whose messages name the rule and the
// value given (CLI11 then prefixes the option's name).

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace sightline::cli {

// Accepts numbers > 0; CLI11's own PositiveNumber names the largest double
// in its message.
inline CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0;
        return CLI::detail::lexical_cast(text, value) && value > 0 ? ""
                                                                   : "must be > 0, got " + text;
      },
      "> 0");
}

// Accepts finite numbers >= 0 (NaN and infinity are no weights or budgets).
inline CLI::Validator NonNegative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0;
        return CLI::detail::lexical_cast(text, value) && std::isfinite(value) && value >= 0
                   ? ""
                   : "must be a number >= 0, got " + text;
      },
      ">= 0");
}

// Accepts decimal integers from 0 to T's maximum. CLI11 reads integers with
// strtoull base 0, so "-1" would become a huge unsigned number and "010"
// octal 8; the check rejects the first and rewrites the second to "10", so
// it must be added with transform(), not check(), which discards the rewrite.
template <typename T>
CLI::Validator NonNegativeInteger() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [stop, error] = std::from_chars(text.data(), end, value);
        if (text.empty() || error != std::errc() || stop != end ||
            value > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) {
          return "must be an integer from 0 to " + std::to_string(std::numeric_limits<T>::max()) +
                 ", got " + text;
        }
        text = std::to_string(value);
        return "";
      },
      ">= 0");
}

}  // namespace sightline::cli
