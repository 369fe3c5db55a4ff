#pragma once
// The HTTP/1.1 request head as RFC 9112 has it, checked before httplib
// parses it. httplib reads heads leniently: it skips lines without a colon
// or ending in a bare LF, keeps "Transfer-Encoding " (space before the
// colon) as a header of another name, and URL-decodes header values. A
// proxy in front that reads the same bytes strictly would then frame the
// request differently from this server (request smuggling), so a head
// that is not exactly what the RFC allows is refused instead.

#include <optional>
#include <string>
#include <string_view>

namespace sightline::server {

// `head`: a request line, header lines and the empty line that ends them.
// Nullopt if it is a strict HTTP/1.0 or HTTP/1.1 request head; else why
// not, naming the line (line 1 is the request line) or header.
std::optional<std::string> CheckHead(std::string_view head);

}  // namespace sightline::server
