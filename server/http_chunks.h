#pragma once
// The framing of a chunked request body (RFC 9112 §7.1), checked byte by
// byte as the body is read. httplib decodes chunked bodies leniently: it
// takes a chunk-size line ending in a bare LF, and ends the body early,
// as if complete, when a chunk's data is followed by anything but CRLF;
// what it leaves unread is then read as the next request. A strict proxy
// in front frames such a body differently (request smuggling), so the
// stream fails the read that breaks the framing instead.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sightline::server {

class ChunkFraming {
 public:
  // Longest chunk-size or trailer line, and trailer section: httplib holds
  // a whole line in memory, and neither counts towards the body's limit.
  static constexpr size_t kMaxLine = 4096;
  static constexpr size_t kMaxTrailers = 64 * 1024;

  // The next bytes of the body, in order. False once they break the
  // framing (and from then on); bytes after the body's end are not looked at.
  bool Feed(std::string_view bytes);
  // The body's last chunk, trailers and final CRLF have been fed.
  bool done() const { return state_ == State::kDone; }
  // What broke the framing, once Feed returned false.
  const std::string& error() const { return error_; }

 private:
  enum class State {
    kSize,       // hex digits of a chunk size
    kSizeSpace,  // whitespace after the size
    kExtension,  // chunk extensions, up to CR
    kSizeLf,     // LF ending the chunk-size line
    kData,       // the chunk's data
    kDataCr,     // CR after the data
    kDataLf,     // LF after the data
    kTrailer,    // a trailer field line, or the final CRLF
    kTrailerLf,  // LF ending a trailer line
    kDone,
    kBroken,
  };
  bool Fail(std::string error);

  State state_ = State::kSize;
  std::uint64_t size_ = 0;  // the chunk's size, then what is left of its data
  size_t line_ = 0;         // bytes of the current chunk-size or trailer line
  size_t trailers_ = 0;     // bytes of the trailer section
  std::string error_;
};

}  // namespace sightline::server
