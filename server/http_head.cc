#include "server/http_head.h"

#include <algorithm>

namespace sightline::server {
namespace {

constexpr auto npos = std::string_view::npos;

bool IsTokenChar(unsigned char c) {
  const unsigned char lower = c | 0x20;
  return (c >= '0' && c <= '9') || (lower >= 'a' && lower <= 'z') ||
         std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) != npos;
}

bool IsToken(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), IsTokenChar);
}

bool IsControl(unsigned char c) { return c < 0x20 || c == 0x7f; }

bool IsSpace(char c) { return c == ' ' || c == '\t'; }

// Characters of a URI's host and port (RFC 3986: unreserved, percent,
// sub-delims, and the colon and brackets of a port and an IPv6 literal).
bool IsHostChar(unsigned char c) {
  const unsigned char lower = c | 0x20;
  return (c >= '0' && c <= '9') || (lower >= 'a' && lower <= 'z') ||
         std::string_view("-._~%!$&'()*+,;=:[]").find(static_cast<char>(c)) != npos;
}

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : c; };
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [&lower](char x, char y) { return lower(x) == lower(y); });
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsSpace(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsSpace(text.back())) text.remove_suffix(1);
  return text;
}

std::string Hex(unsigned char c) {
  constexpr char kDigits[] = "0123456789ABCDEF";
  return {'0', 'x', kDigits[c >> 4], kDigits[c & 0xf]};
}

// What the client sent, quoted, cut to a length a message can carry. Only
// for text already known to hold no control characters.
std::string Quoted(std::string_view text) {
  constexpr size_t kShown = 64;
  if (text.size() <= kShown) return "'" + std::string(text) + "'";
  return "'" + std::string(text.substr(0, kShown)) + "...'";
}

std::string Line(size_t number) { return "line " + std::to_string(number); }

std::optional<std::string> CheckRequestLine(std::string_view line, bool& http11) {
  if (line.empty()) return "request line: empty";
  for (const unsigned char c : line) {
    if (IsControl(c)) return "request line: control character " + Hex(c);
  }
  const size_t first = line.find(' ');
  const size_t second = first == npos ? npos : line.find(' ', first + 1);
  if (second == npos || line.find(' ', second + 1) != npos || first == 0 || second == first + 1 ||
      second + 1 == line.size()) {
    return "request line: not METHOD TARGET VERSION apart by single spaces";
  }
  const std::string_view method = line.substr(0, first);
  const std::string_view target = line.substr(first + 1, second - first - 1);
  const std::string_view version = line.substr(second + 1);
  if (!IsToken(method)) return "request line: the method is not a token";
  for (const unsigned char c : target) {
    if (c >= 0x80) return "request line: the target has a byte outside ASCII (" + Hex(c) + ")";
  }
  if (version != "HTTP/1.1" && version != "HTTP/1.0") {
    return "request line: version " + Quoted(version) + " is not HTTP/1.0 or HTTP/1.1";
  }
  http11 = version == "HTTP/1.1";
  return std::nullopt;
}

}  // namespace

std::optional<std::string> CheckHead(std::string_view head) {
  bool http11 = false;
  size_t hosts = 0;
  bool transfer_encoding = false;
  size_t number = 0;
  for (size_t start = 0; start < head.size();) {
    ++number;
    const size_t lf = head.find('\n', start);
    if (lf == npos) return Line(number) + ": no line end, and no empty line ends the head";
    if (lf == start || head[lf - 1] != '\r') return Line(number) + ": ends in a bare LF, not CRLF";
    const std::string_view line = head.substr(start, lf - 1 - start);
    start = lf + 1;
    if (line.find('\r') != npos) return Line(number) + ": a bare CR, not followed by LF";
    if (number == 1) {
      if (auto refusal = CheckRequestLine(line, http11)) return refusal;
      continue;
    }
    if (line.empty()) {
      if (start != head.size()) return Line(number) + ": the head goes on after its empty line";
      if (hosts > 1) return "Host: " + std::to_string(hosts) + " of them, where one is allowed";
      if (http11 && hosts == 0) return "Host: missing, and an HTTP/1.1 request needs one";
      if (!http11 && transfer_encoding) {
        return "Transfer-Encoding: not allowed on an HTTP/1.0 request (no chunked bodies)";
      }
      return std::nullopt;
    }
    // A continuation of the line before (obs-fold), or whitespace before
    // the first header: either way a lenient parser reads another header.
    if (IsSpace(line.front())) return Line(number) + ": starts with whitespace (obs-fold)";
    const size_t colon = line.find(':');
    if (colon == npos) return Line(number) + ": not a header field (no colon)";
    if (colon == 0) return Line(number) + ": no field name before the colon";
    const std::string_view name = line.substr(0, colon);
    if (IsSpace(name.back())) {
      const std::string_view trimmed = Trim(name);
      return Line(number) + ": whitespace between the field name" +
             (IsToken(trimmed) ? " " + Quoted(trimmed) : "") + " and its colon";
    }
    if (const auto bad = std::find_if_not(name.begin(), name.end(), IsTokenChar);
        bad != name.end()) {
      return Line(number) + ": the field name has " + Hex(static_cast<unsigned char>(*bad)) +
             ", not a token character";
    }
    const std::string_view value = Trim(line.substr(colon + 1));
    for (const unsigned char c : value) {
      if (IsControl(c) && c != '\t') {
        return Line(number) + ": control character " + Hex(c) + " in the value of " + Quoted(name);
      }
    }
    if (EqualsIgnoringCase(name, "Host")) {
      ++hosts;
      // RFC 9112 §3.2: an invalid Host value is refused like a second Host.
      if (!std::all_of(value.begin(), value.end(), IsHostChar)) {
        return Line(number) + ": Host " + Quoted(value) + " is not a host[:port]";
      }
    } else if (EqualsIgnoringCase(name, "Content-Length")) {
      // httplib URL-decodes header values, so the two that frame the body
      // must read as they were sent: "%35" would be a Content-Length of 5.
      if (value.empty() ||
          !std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        return Line(number) + ": Content-Length " + Quoted(value) + " is not a number of bytes";
      }
    } else if (EqualsIgnoringCase(name, "Transfer-Encoding")) {
      transfer_encoding = true;
      if (value.find('%') != npos) {
        return Line(number) + ": Transfer-Encoding " + Quoted(value) +
               " has a '%', which the parser would decode";
      }
    }
  }
  return "no empty line ends the head";
}

}  // namespace sightline::server
