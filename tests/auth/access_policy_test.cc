#include "auth/access_policy.h"

#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "sightline/v1/admin.pb.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/search.pb.h"
#include "tests/support/build_paths.h"

namespace sightline::auth {
namespace {

using testing::SourceDir;

namespace pb = google::protobuf;

// Every method of every sightline.v1 service, as gRPC names it.
std::vector<std::string> AllMethods() {
  const std::vector<const pb::FileDescriptor*> files = {
      v1::CreateTokenRequest::descriptor()->file(), v1::Demonstration::descriptor()->file(),
      v1::LearnRequest::descriptor()->file(), v1::RecognizeRequest::descriptor()->file(),
      v1::StartSearchRequest::descriptor()->file()};
  std::vector<std::string> methods;
  for (const pb::FileDescriptor* file : files) {
    for (int s = 0; s < file->service_count(); ++s) {
      const pb::ServiceDescriptor* service = file->service(s);
      for (int m = 0; m < service->method_count(); ++m)
        methods.push_back("/" + service->full_name() + "/" + service->method(m)->name());
    }
  }
  return methods;
}

TEST(AccessPolicy, EveryMethodOfTheApiHasARule) {
  const std::vector<std::string> methods = AllMethods();
  EXPECT_EQ(methods.size(), 29u);
  for (const std::string& method : methods) {
    const std::optional<v1::Role> role = RequiredRole(method);
    ASSERT_TRUE(role.has_value()) << method;
    EXPECT_NE(*role, v1::ROLE_UNSPECIFIED) << method;
  }
  EXPECT_FALSE(RequiredRole("/sightline.v1.ModelService/Nothing").has_value());
  EXPECT_FALSE(RequiredRole("ModelService/Learn").has_value());
}

TEST(AccessPolicy, RobotsReadAndRecognizeTrainersChangeAdminsManageTokens) {
  EXPECT_EQ(RequiredRole("/sightline.v1.RecognitionService/Recognize"), v1::ROLE_ROBOT);
  EXPECT_EQ(RequiredRole("/sightline.v1.SearchService/ReportDetections"), v1::ROLE_ROBOT);
  EXPECT_EQ(RequiredRole("/sightline.v1.ModelService/GetModel"), v1::ROLE_ROBOT);
  for (const char* write :
       {"/sightline.v1.DemonstrationService/UploadDemonstration",
        "/sightline.v1.DemonstrationService/DeleteDemonstration",
        "/sightline.v1.ModelService/Learn", "/sightline.v1.ModelService/DeleteModel",
        "/sightline.v1.ModelService/ImportModel",
        "/sightline.v1.EnvironmentService/PutEnvironment"}) {
    EXPECT_EQ(RequiredRole(write), v1::ROLE_TRAINER) << write;
  }
  EXPECT_EQ(RequiredRole("/sightline.v1.AdminService/CreateToken"), v1::ROLE_ADMIN);
  EXPECT_TRUE(Allows(v1::ROLE_ADMIN, v1::ROLE_ROBOT));
  EXPECT_TRUE(Allows(v1::ROLE_TRAINER, v1::ROLE_TRAINER));
  EXPECT_FALSE(Allows(v1::ROLE_ROBOT, v1::ROLE_TRAINER));
  EXPECT_FALSE(Allows(v1::ROLE_TRAINER, v1::ROLE_ADMIN));
  EXPECT_FALSE(Allows(v1::ROLE_UNSPECIFIED, v1::ROLE_ROBOT));
}

// docs/security.md lists, per role, the methods that need exactly that role.
TEST(AccessPolicy, TheDocsTableSaysWhatThePolicySays) {
  std::ifstream in(SourceDir() / "docs" / "security.md");
  std::stringstream text;
  text << in.rdbuf();
  std::map<std::string, std::set<std::string>> rows;  // role -> "Service/Method"s
  std::istringstream lines(text.str());
  for (std::string line; std::getline(lines, line);) {
    for (const char* role : {"robot", "trainer", "admin"}) {
      const std::string start = std::string("| ") + role + " | ";
      if (!line.starts_with(start) || !line.ends_with(" |")) continue;
      std::istringstream cell(line.substr(start.size(), line.size() - start.size() - 2));
      for (std::string item; std::getline(cell, item, ',');) {
        rows[role].insert(item.substr(item.find_first_not_of(' ')));
      }
    }
  }
  ASSERT_EQ(rows.size(), 3u) << "the roles table of docs/security.md";
  std::size_t listed_count = 0;
  for (const auto& [row, items] : rows) listed_count += items.size();
  EXPECT_EQ(listed_count, AllMethods().size());
  for (const std::string& method : AllMethods()) {
    const std::string listed = method.substr(std::string("/sightline.v1.").size());
    const std::string role(RoleName(*RequiredRole(method)));
    for (const auto& [row, items] : rows) {
      EXPECT_EQ(items.contains(listed), row == role) << listed << " in the " << row << " row";
    }
  }
}

}  // namespace
}  // namespace sightline::auth
