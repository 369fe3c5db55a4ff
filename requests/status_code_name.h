#pragma once
// The names of gRPC status codes as the API's JSON errors, the logs, the
// metrics and the CLI spell them ("NOT_FOUND").

#include <grpcpp/support/status.h>

#include <string>

namespace sightline::requests {

// "OK", "CANCELLED", ...; "CODE_<n>" for a number no code has.
std::string StatusCodeName(grpc::StatusCode code);

}  // namespace sightline::requests
