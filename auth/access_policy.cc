#include "auth/access_policy.h"

#include <array>
#include <utility>

namespace sightline::auth {
namespace {

// Robots recognize, predict, plan views, run search sessions and read what
// they need for that; trainers also change a namespace's demonstrations,
// models, jobs and maps; admins also manage tokens.
constexpr std::array<std::pair<std::string_view, v1::Role>, 29> kPolicy{{
    {"/sightline.v1.RecognitionService/Recognize", v1::ROLE_ROBOT},
    {"/sightline.v1.RecognitionService/PredictPoses", v1::ROLE_ROBOT},
    {"/sightline.v1.RecognitionService/NextBestView", v1::ROLE_ROBOT},
    {"/sightline.v1.SearchService/StartSearch", v1::ROLE_ROBOT},
    {"/sightline.v1.SearchService/ReportDetections", v1::ROLE_ROBOT},
    {"/sightline.v1.SearchService/NextView", v1::ROLE_ROBOT},
    {"/sightline.v1.SearchService/GetSearch", v1::ROLE_ROBOT},
    {"/sightline.v1.SearchService/EndSearch", v1::ROLE_ROBOT},
    {"/sightline.v1.ModelService/ListModels", v1::ROLE_ROBOT},
    {"/sightline.v1.ModelService/GetModel", v1::ROLE_ROBOT},
    {"/sightline.v1.ModelService/ExportModel", v1::ROLE_ROBOT},
    {"/sightline.v1.ModelService/GetJob", v1::ROLE_ROBOT},
    {"/sightline.v1.ModelService/WatchJob", v1::ROLE_ROBOT},
    {"/sightline.v1.ModelService/ListJobs", v1::ROLE_ROBOT},
    {"/sightline.v1.EnvironmentService/GetEnvironment", v1::ROLE_ROBOT},
    {"/sightline.v1.EnvironmentService/ListEnvironments", v1::ROLE_ROBOT},
    {"/sightline.v1.DemonstrationService/UploadDemonstration", v1::ROLE_TRAINER},
    {"/sightline.v1.DemonstrationService/ListDemonstrations", v1::ROLE_TRAINER},
    {"/sightline.v1.DemonstrationService/GetDemonstration", v1::ROLE_TRAINER},
    {"/sightline.v1.DemonstrationService/DeleteDemonstration", v1::ROLE_TRAINER},
    {"/sightline.v1.ModelService/Learn", v1::ROLE_TRAINER},
    {"/sightline.v1.ModelService/CancelJob", v1::ROLE_TRAINER},
    {"/sightline.v1.ModelService/DeleteModel", v1::ROLE_TRAINER},
    {"/sightline.v1.ModelService/ImportModel", v1::ROLE_TRAINER},
    {"/sightline.v1.EnvironmentService/PutEnvironment", v1::ROLE_TRAINER},
    {"/sightline.v1.EnvironmentService/DeleteEnvironment", v1::ROLE_TRAINER},
    {"/sightline.v1.AdminService/CreateToken", v1::ROLE_ADMIN},
    {"/sightline.v1.AdminService/ListTokens", v1::ROLE_ADMIN},
    {"/sightline.v1.AdminService/RevokeToken", v1::ROLE_ADMIN},
}};

}  // namespace

std::optional<v1::Role> RequiredRole(std::string_view method) {
  for (const auto& [name, role] : kPolicy) {
    if (name == method) return role;
  }
  return std::nullopt;
}

bool ManagesTokens(std::string_view method) {
  return method.starts_with("/sightline.v1.AdminService/");
}

bool Allows(v1::Role held, v1::Role required) { return held >= required; }

std::string_view RoleName(v1::Role role) {
  switch (role) {
    case v1::ROLE_ROBOT:
      return "robot";
    case v1::ROLE_TRAINER:
      return "trainer";
    case v1::ROLE_ADMIN:
      return "admin";
    default:
      return "unspecified";
  }
}

}  // namespace sightline::auth
