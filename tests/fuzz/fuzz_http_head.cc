// libFuzzer target: CheckHead (server/http_head.h), the strict reading of
// a request head, on any bytes. A refusal must say why. A head it accepts
// is checked again here, written from the RFC rather than from CheckHead,
// for what a lenient parser would read otherwise: one head ending in its
// only empty line; CR and LF only as CRLF; no control characters but HTAB
// in values; a request line of three parts apart by single spaces, of
// version HTTP/1.0 or HTTP/1.1; no folded lines; a field name of token
// characters right before each colon; one Host (none on HTTP/1.0), and no
// Transfer-Encoding on HTTP/1.0. Any crash, sanitizer report, or accepted
// head breaking one of these is a finding.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "server/http_head.h"

namespace {

bool IsTokenChar(unsigned char c) {
  return c > 0x20 && c < 0x7f &&
         std::string_view("\"(),/:;<=>?@[\\]{}").find(static_cast<char>(c)) ==
             std::string_view::npos;
}

bool NameIs(std::string_view name, std::string_view wanted) {
  return std::equal(name.begin(), name.end(), wanted.begin(), wanted.end(),
                    [](char a, char b) { return (a | 0x20) == (b | 0x20); });
}

void Check(bool holds) {
  if (!holds) std::abort();
}

void CheckAccepted(std::string_view head) {
  Check(head.ends_with("\r\n\r\n") && head.find("\r\n\r\n") == head.size() - 4);
  for (size_t i = 0; i < head.size(); ++i) {
    const unsigned char c = head[i];
    if (c == '\r') Check(i + 1 < head.size() && head[i + 1] == '\n');
    if (c == '\n') Check(i > 0 && head[i - 1] == '\r');
    Check(c >= 0x20 || c == '\t' || c == '\r' || c == '\n');
    Check(c != 0x7f);
  }
  std::vector<std::string_view> lines;
  for (size_t start = 0; start + 2 < head.size();) {
    const size_t end = head.find("\r\n", start);
    lines.push_back(head.substr(start, end - start));
    start = end + 2;
  }
  Check(!lines.empty());
  const std::string_view request = lines.front();
  Check(std::count(request.begin(), request.end(), ' ') == 2);
  Check(request.find('\t') == std::string_view::npos);
  Check(!request.starts_with(' ') && request.find("  ") == std::string_view::npos);
  const bool http11 = request.ends_with(" HTTP/1.1");
  Check(http11 || request.ends_with(" HTTP/1.0"));
  size_t hosts = 0;
  size_t transfer_encodings = 0;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    Check(!line.empty() && line.front() != ' ' && line.front() != '\t');
    const size_t colon = line.find(':');
    Check(colon != std::string_view::npos && colon > 0);
    const std::string_view name = line.substr(0, colon);
    Check(std::all_of(name.begin(), name.end(),
                      [](char c) { return IsTokenChar(static_cast<unsigned char>(c)); }));
    if (NameIs(name, "host")) ++hosts;
    if (NameIs(name, "transfer-encoding")) ++transfer_encodings;
  }
  Check(hosts <= 1);
  if (http11) Check(hosts == 1);
  Check(http11 || transfer_encodings == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view head(reinterpret_cast<const char*>(data), size);
  const auto refusal = sightline::server::CheckHead(head);
  if (refusal) {
    Check(!refusal->empty());
  } else {
    CheckAccepted(head);
  }
  return 0;
}
