// The methods of later milestones (see docs/api.md).
#include "server/services.h"

namespace sightline::server {
namespace {

grpc::Status Pending(const char* method, const char* milestone) {
  return {grpc::StatusCode::UNIMPLEMENTED,
          std::string(method) + " is not implemented yet: it arrives with " + milestone};
}

constexpr const char* kActiveSearch =
    "active search (pose prediction, next-best-view, search sessions)";
constexpr const char* kFrontDoor = "the production front door (TLS, tokens, HTTP/JSON)";

}  // namespace

grpc::Status EnvironmentService::PutEnvironment(grpc::ServerContext*,
                                                const v1::PutEnvironmentRequest*,
                                                v1::Environment*) {
  return Pending("EnvironmentService.PutEnvironment", kActiveSearch);
}
grpc::Status EnvironmentService::GetEnvironment(grpc::ServerContext*,
                                                const v1::GetEnvironmentRequest*,
                                                v1::Environment*) {
  return Pending("EnvironmentService.GetEnvironment", kActiveSearch);
}
grpc::Status EnvironmentService::ListEnvironments(grpc::ServerContext*,
                                                  const v1::ListEnvironmentsRequest*,
                                                  v1::ListEnvironmentsResponse*) {
  return Pending("EnvironmentService.ListEnvironments", kActiveSearch);
}
grpc::Status EnvironmentService::DeleteEnvironment(grpc::ServerContext*,
                                                   const v1::DeleteEnvironmentRequest*,
                                                   v1::DeleteEnvironmentResponse*) {
  return Pending("EnvironmentService.DeleteEnvironment", kActiveSearch);
}

grpc::Status SearchService::StartSearch(grpc::ServerContext*, const v1::StartSearchRequest*,
                                        v1::SearchSession*) {
  return Pending("SearchService.StartSearch", kActiveSearch);
}
grpc::Status SearchService::ReportDetections(grpc::ServerContext*,
                                             const v1::ReportDetectionsRequest*,
                                             v1::ReportDetectionsResponse*) {
  return Pending("SearchService.ReportDetections", kActiveSearch);
}
grpc::Status SearchService::NextView(grpc::ServerContext*, const v1::NextViewRequest*,
                                     v1::NextBestViewResponse*) {
  return Pending("SearchService.NextView", kActiveSearch);
}
grpc::Status SearchService::GetSearch(grpc::ServerContext*, const v1::GetSearchRequest*,
                                      v1::SearchSession*) {
  return Pending("SearchService.GetSearch", kActiveSearch);
}
grpc::Status SearchService::EndSearch(grpc::ServerContext*, const v1::EndSearchRequest*,
                                      v1::SearchSession*) {
  return Pending("SearchService.EndSearch", kActiveSearch);
}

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

grpc::Status RecognitionService::PredictPoses(grpc::ServerContext*, const v1::PredictPosesRequest*,
                                              v1::PredictPosesResponse*) {
  return Pending("RecognitionService.PredictPoses", kActiveSearch);
}
grpc::Status RecognitionService::NextBestView(grpc::ServerContext*, const v1::NextBestViewRequest*,
                                              v1::NextBestViewResponse*) {
  return Pending("RecognitionService.NextBestView", kActiveSearch);
}

}  // namespace sightline::server
