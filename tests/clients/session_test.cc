#include "clients/sightline/session.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "clients/sightline/recognize_input.h"
#include "sightline/v1/model.pb.h"

namespace sightline::cli {
namespace {

TEST(ExitCodes, FollowTheDocumentedTable) {
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::OK), 0);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::INTERNAL), 1);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::UNIMPLEMENTED), 1);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::NOT_FOUND), 3);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::INVALID_ARGUMENT), 4);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::FAILED_PRECONDITION), 4);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::ALREADY_EXISTS), 4);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::UNAVAILABLE), 5);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::DEADLINE_EXCEEDED), 5);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::UNAUTHENTICATED), 7);
  EXPECT_EQ(ExitCodeFor(grpc::StatusCode::PERMISSION_DENIED), 7);
}

TEST(RpcError, CarriesCodeNameAndServerMessage) {
  const CommandError error = RpcError(grpc::Status(grpc::StatusCode::NOT_FOUND, "no model \"x\""));
  EXPECT_EQ(error.exit_code(), kExitNotFound);
  EXPECT_EQ(error.code(), "NOT_FOUND");
  EXPECT_STREQ(error.what(), "no model \"x\"");
}

TEST(Json, UsesTheProtobufMappingAndPrintsDefaults) {
  v1::DeleteModelResponse response;
  EXPECT_EQ(ToJson(response), "{\n  \"deletedVersions\": 0\n}\n");
  v1::Job job;
  job.set_id("job-1");
  job.set_model_version(7);
  const std::string text = ToJson(job);
  EXPECT_NE(text.find("\"id\": \"job-1\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"modelVersion\": \"7\""), std::string::npos) << text;  // int64 as string
  EXPECT_NE(text.find("\"state\": \"JOB_STATE_UNSPECIFIED\""), std::string::npos) << text;
  EXPECT_EQ(ToJsonList("jobs", {&job, &job}).find("{\n  \"jobs\": [\n    {"), 0u);
}

TEST(Json, ErrorDocument) {
  EXPECT_EQ(ErrorJson("NOT_FOUND", "no \"x\""),
            "{\n  \"error\": {\n    \"code\": \"NOT_FOUND\",\n    \"message\": \"no \\\"x\\\"\"\n  "
            "}\n}\n");
}

TEST(Session, ServerAddressFromFlagEnvironmentOrDefault) {
  Session session;
  ::unsetenv("SIGHTLINE_SERVER");
  EXPECT_EQ(session.ServerAddress(), "localhost:50051");
  ::setenv("SIGHTLINE_SERVER", "robot-1:6000", 1);
  EXPECT_EQ(session.ServerAddress(), "robot-1:6000");
  session.options.server = "other:1";
  EXPECT_EQ(session.ServerAddress(), "other:1");
  ::unsetenv("SIGHTLINE_SERVER");
}

int InputExitCode(const std::string& text, std::string* message) {
  try {
    ParseRecognizeInput("q.json", text);
  } catch (const CommandError& e) {
    *message = e.what();
    return e.exit_code();
  }
  return 0;
}

TEST(RecognizeInput, ObjectsFileOrFirstSnapshotOfADemonstration) {
  const std::string object =
      R"({"type":"Cup","id":"1","position":[1,2,3],"orientation":[1,0,0,0]})";
  EXPECT_EQ(ParseRecognizeInput("q.json", R"({"objects":[)" + object + "," + object + "]}").size(),
            2u);

  const std::string demonstration = R"({"category":"c","snapshots":[{"objects":[)" + object +
                                    R"(]},{"objects":[)" + object + "," + object + "]}]}";
  const auto objects = ParseRecognizeInput("d.json", demonstration);
  ASSERT_EQ(objects.size(), 1u);
  EXPECT_EQ(objects[0].pose().position().z(), 3);
}

TEST(RecognizeInput, ErrorsNameTheFileAndAreUsageErrors) {
  std::string message;
  EXPECT_EQ(InputExitCode("{\"objects\": [", &message), kExitUsage);
  EXPECT_EQ(message.rfind("q.json: ", 0), 0u) << message;
  EXPECT_EQ(InputExitCode(R"({"objects":[{"type":"Cup","id":"1","position":[1,2],)"
                          R"("orientation":[1,0,0,0]}]})",
                          &message),
            kExitUsage);
  EXPECT_NE(message.find("objects[0].position"), std::string::npos) << message;
  EXPECT_EQ(InputExitCode(R"({"category":"c","snapshots":[]})", &message), kExitUsage);
  EXPECT_NE(message.find("no snapshot"), std::string::npos) << message;
}

TEST(ReadInputFile, NamesTheFileItCannotOpen) {
  try {
    ReadInputFile("/nonexistent/q.json");
    FAIL();
  } catch (const CommandError& e) {
    EXPECT_EQ(e.exit_code(), kExitUsage);
    EXPECT_STREQ(e.what(), "/nonexistent/q.json: cannot open file");
  }
}

}  // namespace
}  // namespace sightline::cli
