#include "server/http_chunks.h"

#include <algorithm>
#include <limits>
#include <utility>

namespace sightline::server {
namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool IsControl(unsigned char c) { return (c < 0x20 && c != '\t') || c == 0x7f; }

std::string Hex(unsigned char c) {
  constexpr char kDigits[] = "0123456789ABCDEF";
  return {'0', 'x', kDigits[c >> 4], kDigits[c & 0xf]};
}

}  // namespace

bool ChunkFraming::Fail(std::string error) {
  state_ = State::kBroken;
  error_ = std::move(error);
  return false;
}

bool ChunkFraming::Feed(std::string_view bytes) {
  for (size_t i = 0; i < bytes.size(); ++i) {
    const char c = bytes[i];
    switch (state_) {
      case State::kDone:
        return true;
      case State::kBroken:
        return false;
      case State::kData: {
        const size_t n = static_cast<size_t>(std::min<std::uint64_t>(size_, bytes.size() - i));
        size_ -= n;
        i += n - 1;
        if (size_ == 0) state_ = State::kDataCr;
        continue;
      }
      case State::kDataCr:
        if (c == '\n') return Fail("chunk data: followed by a bare LF, not CRLF");
        if (c != '\r') return Fail("chunk data: longer than its size, or not followed by CRLF");
        state_ = State::kDataLf;
        continue;
      case State::kDataLf:
        if (c != '\n') return Fail("chunk data: followed by a bare CR, not CRLF");
        state_ = State::kSize;
        size_ = 0;
        line_ = 0;
        continue;
      case State::kSizeLf:
        if (c != '\n') return Fail("chunk-size line: a bare CR, not followed by LF");
        line_ = 0;
        state_ = size_ == 0 ? State::kTrailer : State::kData;
        continue;
      case State::kTrailerLf:
        if (c != '\n') return Fail("trailer: a bare CR, not followed by LF");
        state_ = line_ == 0 ? State::kDone : State::kTrailer;
        line_ = 0;
        continue;
      default:
        break;
    }
    // The states that read a line: a chunk-size line or a trailer line.
    if (++line_ > kMaxLine) {
      return Fail("chunk-size or trailer line: longer than " + std::to_string(kMaxLine) + " bytes");
    }
    if (state_ == State::kTrailer) {
      if (++trailers_ > kMaxTrailers) {
        return Fail("trailers: longer than " + std::to_string(kMaxTrailers) + " bytes");
      }
      if (c == '\r') {
        --line_;
        state_ = State::kTrailerLf;
      } else if (c == '\n') {
        return Fail("trailer: ends in a bare LF, not CRLF");
      } else if (IsControl(static_cast<unsigned char>(c))) {
        return Fail("trailer: control character " + Hex(static_cast<unsigned char>(c)));
      }
      continue;
    }
    if (c == '\n') return Fail("chunk-size line: ends in a bare LF, not CRLF");
    if (c == '\r' && line_ > 1) {
      state_ = State::kSizeLf;
      continue;
    }
    switch (state_) {
      case State::kSize:
        if (const int digit = HexValue(c); digit >= 0) {
          if (size_ > std::numeric_limits<std::uint64_t>::max() >> 4) {
            return Fail("chunk size: does not fit in 64 bits");
          }
          size_ = size_ << 4 | static_cast<std::uint64_t>(digit);
        } else if (line_ == 1) {
          return Fail("chunk size: " + Hex(static_cast<unsigned char>(c)) +
                      " where a hex digit starts the line");
        } else if (c == ' ' || c == '\t') {
          state_ = State::kSizeSpace;
        } else if (c == ';') {
          state_ = State::kExtension;
        } else {
          return Fail("chunk-size line: " + Hex(static_cast<unsigned char>(c)) +
                      " after the size, where only a ';' extension may follow");
        }
        continue;
      case State::kSizeSpace:
        if (c == ';') {
          state_ = State::kExtension;
        } else if (c != ' ' && c != '\t') {
          return Fail("chunk-size line: " + Hex(static_cast<unsigned char>(c)) +
                      " after the size, where only a ';' extension may follow");
        }
        continue;
      default:  // kExtension
        if (IsControl(static_cast<unsigned char>(c))) {
          return Fail("chunk-size line: control character " + Hex(static_cast<unsigned char>(c)) +
                      " in an extension");
        }
        continue;
    }
  }
  return state_ != State::kBroken;
}

}  // namespace sightline::server
