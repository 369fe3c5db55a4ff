// The methods of later milestones (see docs/api.md).
#include "server/services.h"

namespace sightline::server {
namespace {

grpc::Status Pending(const char* method, const char* milestone) {
  return {grpc::StatusCode::UNIMPLEMENTED,
          std::string(method) + " is not implemented yet: it arrives with " + milestone};
}

constexpr const char* kFrontDoor = "the production front door (TLS, tokens, HTTP/JSON)";

}  // namespace

grpc::Status AdminService::CreateToken(grpc::ServerContext*, const v1::CreateTokenRequest*,
                                       v1::CreateTokenResponse*) {
  return Pending("AdminService.CreateToken", kFrontDoor);
}
grpc::Status AdminService::ListTokens(grpc::ServerContext*, const v1::ListTokensRequest*,
                                      v1::ListTokensResponse*) {
  return Pending("AdminService.ListTokens", kFrontDoor);
}
grpc::Status AdminService::RevokeToken(grpc::ServerContext*, const v1::RevokeTokenRequest*,
                                       v1::RevokeTokenResponse*) {
  return Pending("AdminService.RevokeToken", kFrontDoor);
}

}  // namespace sightline::server
