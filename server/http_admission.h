#pragma once
// What the HTTP gateway checks of a request's head before any handler runs
// or any body byte is read: who may send it (Origin, Host) and what its
// body may be (type, size, encodings). Pure functions of the headers.

#include <grpcpp/support/status.h>
#include <httplib.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::server {

// A refusal: the HTTP status to answer and the error it carries.
struct Refusal {
  int http_status = 0;
  grpc::Status status;
};

struct AdmissionRules {
  size_t max_body_bytes = 0;
  bool check_host = false;  // see HttpGateway::Options
  std::vector<std::string> allowed_hosts;
};

// `takes_body`: the request is a POST to an API method. Empty: admitted.
std::optional<Refusal> Admit(const httplib::Request& request, bool takes_body,
                             const AdmissionRules& rules);

// Whether a Host header value names this server for `rules` (an IP address,
// localhost, *.localhost or an allowed name; any port).
bool IsAllowedHost(std::string_view host, const std::vector<std::string>& allowed);

}  // namespace sightline::server
