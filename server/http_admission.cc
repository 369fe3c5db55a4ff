#include "server/http_admission.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <optional>

namespace sightline::server {
namespace {

std::string Lower(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower;
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

Refusal Refuse(int http_status, grpc::StatusCode code, std::string message) {
  return {http_status, {code, std::move(message)}};
}

// Host without its port, lower case, brackets of an IPv6 literal removed;
// nullopt if malformed.
std::optional<std::string> HostName(std::string_view host) {
  host = Trim(host);
  if (!host.empty() && host.front() == '[') {
    const size_t close = host.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    const std::string_view rest = host.substr(close + 1);
    if (!rest.empty() && rest.front() != ':') return std::nullopt;
    return Lower(host.substr(1, close - 1));
  }
  const size_t colon = host.find(':');
  if (colon != std::string_view::npos) {
    if (host.find(':', colon + 1) != std::string_view::npos) return std::nullopt;
    host = host.substr(0, colon);
  }
  std::string name = Lower(host);
  if (!name.empty() && name.back() == '.') name.pop_back();
  return name;
}

bool IsIpLiteral(const std::string& name) {
  unsigned char address[16];
  return inet_pton(AF_INET, name.c_str(), address) == 1 ||
         inet_pton(AF_INET6, name.c_str(), address) == 1;
}

// The scheme://authority of an Origin header compared with the Host header:
// the page that sent the request was served from this server.
bool IsSameOrigin(std::string_view origin, std::string_view host) {
  const size_t scheme_end = origin.find("://");
  if (scheme_end == std::string_view::npos) return false;
  const std::string scheme = Lower(origin.substr(0, scheme_end));
  std::string authority = Lower(origin.substr(scheme_end + 3));
  std::string target = Lower(Trim(host));
  const auto strip_default = [&scheme](std::string& hostport) {
    const std::string port = scheme == "https" ? ":443" : scheme == "http" ? ":80" : "";
    if (!port.empty() && hostport.size() > port.size() &&
        hostport.compare(hostport.size() - port.size(), port.size(), port) == 0)
      hostport.resize(hostport.size() - port.size());
  };
  strip_default(authority);
  strip_default(target);
  return !authority.empty() && authority == target;
}

std::optional<Refusal> AdmitBody(const httplib::Request& request, bool takes_body,
                                 size_t max_body_bytes) {
  const bool has_length = request.has_header("Content-Length");
  const bool has_transfer = request.has_header("Transfer-Encoding");
  size_t length = 0;
  if (has_length) {
    const std::string value(Trim(request.get_header_value("Content-Length")));
    const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), length);
    if (value.empty() || error != std::errc() || end != value.data() + value.size() ||
        request.get_header_value_count("Content-Length") != 1) {
      return Refuse(400, grpc::StatusCode::INVALID_ARGUMENT,
                    "Content-Length: not one non-negative number");
    }
  }
  if (has_transfer) {
    if (has_length) {
      return Refuse(400, grpc::StatusCode::INVALID_ARGUMENT,
                    "Transfer-Encoding: not allowed together with Content-Length");
    }
    if (Lower(Trim(request.get_header_value("Transfer-Encoding"))) != "chunked" ||
        request.get_header_value_count("Transfer-Encoding") != 1) {
      return Refuse(501, grpc::StatusCode::UNIMPLEMENTED,
                    "Transfer-Encoding: only 'chunked' is supported");
    }
  }
  const bool has_body = has_transfer || length > 0;
  if (!takes_body) {
    if (!has_body) return std::nullopt;
    return Refuse(400, grpc::StatusCode::INVALID_ARGUMENT,
                  "body: only POST /v1/<Service>/<Method> takes a body");
  }
  if (!has_length && !has_transfer) {
    return Refuse(411, grpc::StatusCode::INVALID_ARGUMENT,
                  "body: a POST needs a body (-d '{}' for the empty message) or Content-Length: 0");
  }
  if (length > max_body_bytes) {
    return Refuse(413, grpc::StatusCode::RESOURCE_EXHAUSTED,
                  "body: larger than the server's limit of " + std::to_string(max_body_bytes) +
                      " bytes (--max-message-mb): Content-Length " + std::to_string(length));
  }
  const std::string type = Lower(Trim(request.get_header_value("Content-Type")));
  if (Trim(std::string_view(type).substr(0, type.find(';'))) != "application/json") {
    // Also what keeps a cross-site page out: it cannot send this type
    // without a CORS preflight, which this server never grants.
    return Refuse(415, grpc::StatusCode::INVALID_ARGUMENT,
                  "Content-Type: POST bodies must be application/json, got '" +
                      request.get_header_value("Content-Type") +
                      "' (curl: -H 'Content-Type: application/json')");
  }
  if (request.has_header("Content-Encoding")) {
    const std::string encoding = Lower(Trim(request.get_header_value("Content-Encoding")));
    if (encoding != "gzip" && encoding != "deflate" && encoding != "br" && encoding != "identity") {
      return Refuse(415, grpc::StatusCode::INVALID_ARGUMENT,
                    "Content-Encoding: '" + request.get_header_value("Content-Encoding") +
                        "' is not supported (gzip, deflate, br or none)");
    }
  }
  return std::nullopt;
}

}  // namespace

bool IsAllowedHost(std::string_view host, const std::vector<std::string>& allowed) {
  const std::optional<std::string> name = HostName(host);
  if (!name || name->empty()) return false;
  if (IsIpLiteral(*name)) return true;
  if (*name == "localhost" || (name->size() > 10 && name->ends_with(".localhost"))) return true;
  return std::any_of(allowed.begin(), allowed.end(), [&name](const std::string& entry) {
    return entry == "*" || Lower(entry) == *name;
  });
}

std::optional<Refusal> Admit(const httplib::Request& request, bool takes_body,
                             const AdmissionRules& rules) {
  const std::string host = request.get_header_value("Host");
  if (rules.check_host && request.has_header("Host") && !IsAllowedHost(host, rules.allowed_hosts)) {
    return Refuse(403, grpc::StatusCode::PERMISSION_DENIED,
                  "Host: '" + host +
                      "' is not this server's name; with auth off only IP addresses, localhost "
                      "and the names of --http-allowed-hosts are served (DNS rebinding)");
  }
  if (request.has_header("Origin") && !IsSameOrigin(request.get_header_value("Origin"), host)) {
    return Refuse(403, grpc::StatusCode::PERMISSION_DENIED,
                  "Origin: '" + request.get_header_value("Origin") +
                      "' is another site; cross-site requests are refused");
  }
  if (Lower(request.get_header_value("Sec-Fetch-Site")) == "cross-site") {
    return Refuse(403, grpc::StatusCode::PERMISSION_DENIED,
                  "Sec-Fetch-Site: cross-site requests are refused");
  }
  return AdmitBody(request, takes_body, rules.max_body_bytes);
}

}  // namespace sightline::server
