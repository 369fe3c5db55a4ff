// Tokens, roles and auth over the wire (docs/security.md). The server runs
// with --auth on; its first admin token is made on its store with
// `sightline admin token create --store`, as an operator bootstraps a
// deployment, and the robot and trainer tokens through the server. Every
// method of the API is called with no token, bad tokens and each role.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <gtest/gtest.h>
#include <httplib.h>  // after Eigen-using headers: resolv.h defines _res

#include <map>
#include <set>
#include <string>
#include <vector>

#include "auth/access_policy.h"
#include "requests/http_transcoder.h"
#include "server/forwarded_call.h"
#include "sightline/v1/admin.grpc.pb.h"
#include "sightline/v1/search.grpc.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/build_paths.h"

namespace sightline::integration {
namespace {

using testing::CliProgram;

namespace pb = google::protobuf;

std::vector<const pb::MethodDescriptor*> AllMethods() {
  std::vector<const pb::MethodDescriptor*> methods;
  for (const pb::FileDescriptor* file :
       {v1::CreateTokenRequest::descriptor()->file(), v1::Demonstration::descriptor()->file(),
        v1::LearnRequest::descriptor()->file(), v1::RecognizeRequest::descriptor()->file(),
        v1::StartSearchRequest::descriptor()->file()}) {
    for (int s = 0; s < file->service_count(); ++s) {
      for (int m = 0; m < file->service(s)->method_count(); ++m)
        methods.push_back(file->service(s)->method(m));
    }
  }
  return methods;
}

std::string Trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

class Access : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    StopServer();
    admin_ = CreateOnStore("admin", "default");
    // These tests fail many tokens from one address on purpose; the
    // throttle has a test of its own.
    StartServer({"--auth", "on", "--http-listen", "127.0.0.1:0", "--auth-failure-burst", "1e6"});
  }

  std::string StoreUrl() const { return "sqlite://" + db_path().string(); }

  // `sightline admin token create --store`: the secret is stdout.
  std::string CreateOnStore(const std::string& role, const std::string& space) {
    const CliResult made = RawCli(
        {"admin", "token", "create", "--role", role, "--namespace", space, "--store", StoreUrl()});
    EXPECT_EQ(made.code(), 0) << made.err;
    return Trimmed(made.out);
  }

  // An admin token of every namespace, made on the store as the only place
  // that makes one.
  std::string CreateForAllNamespaces() {
    const CliResult made = RawCli(
        {"admin", "token", "create", "--role", "admin", "--all-namespaces", "--store", StoreUrl()});
    EXPECT_EQ(made.code(), 0) << made.err;
    return Trimmed(made.out);
  }

  // The same through the server, with an admin token (by default the
  // fixture's, of namespace default).
  std::string CreateThroughServer(const std::string& role, const std::string& space,
                                  const std::string& by = "") {
    const CliResult made = Cli({"--token", by.empty() ? admin_ : by, "admin", "token", "create",
                                "--role", role, "--namespace", space});
    EXPECT_EQ(made.code(), 0) << made.err;
    return Trimmed(made.out);
  }

  static std::string IdOf(const std::string& secret) { return secret.substr(3, 16); }

  // `method` with one empty request (a default message of its input type),
  // over gRPC, with `secret` as bearer token (none if empty).
  grpc::Status Call(const pb::MethodDescriptor& method, const std::string& secret) {
    grpc::GenericStub stub(channel());
    server::ForwardedCall::Metadata metadata;
    if (!secret.empty()) metadata.emplace_back("authorization", "Bearer " + secret);
    server::ForwardedCall call(stub, requests::GrpcMethodName(method), metadata,
                               std::chrono::system_clock::now() + std::chrono::seconds(60));
    call.Write("");  // the empty message of any type
    call.WritesDone();
    std::string ignored;
    while (call.Read(ignored)) {
    }
    return call.Finish();
  }

  grpc::Status Recognize(const std::string& secret) {
    grpc::ClientContext context;
    SetDeadline(context);
    if (!secret.empty()) context.AddMetadata("authorization", "Bearer " + secret);
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
    v1::RecognizeResponse response;
    return recognition().Recognize(&context, request, &response);
  }

  std::string admin_;
};

TEST_F(Access, NoTokenOrABadOneIsUnauthenticatedForEveryMethod) {
  std::string wrong_key = admin_;
  wrong_key.back() = wrong_key.back() == '0' ? '1' : '0';
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"", "no token"},
      {"not-a-token", "not a Sightline token"},
      {"sl_0000000000000000_" + std::string(64, '0'), "not accepted"},
      {wrong_key, "not accepted"}};
  for (const pb::MethodDescriptor* method : AllMethods()) {
    for (const auto& [secret, why] : bad) {
      const grpc::Status status = Call(*method, secret);
      EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED)
          << method->full_name() << " with " << why << ": " << StatusText(status);
      EXPECT_NE(status.error_message().find(why), std::string::npos) << status.error_message();
    }
  }
  // The same over HTTP: 401 and the gRPC code in the body.
  httplib::Client web("127.0.0.1", server().http_port());
  for (const pb::MethodDescriptor* method : AllMethods()) {
    const std::string path = "/v1/" + method->service()->name() + "/" + method->name();
    const auto answer =
        web.Post(path, method->client_streaming() ? "[]" : "{}", "application/json");
    ASSERT_TRUE(answer) << path;
    EXPECT_EQ(answer->status, 401) << path << ": " << answer->body;
    EXPECT_NE(answer->body.find("\"UNAUTHENTICATED\""), std::string::npos) << answer->body;
  }
  const auto with_token =
      web.Post("/v1/ModelService/ListModels", {{"Authorization", "Bearer " + admin_}}, "{}",
               "application/json");
  ASSERT_TRUE(with_token);
  EXPECT_EQ(with_token->status, 200) << with_token->body;
}

TEST_F(Access, EachRoleMayCallExactlyTheMethodsOfItsRole) {
  const std::map<v1::Role, std::string> tokens = {
      {v1::ROLE_ROBOT, CreateThroughServer("robot", "default")},
      {v1::ROLE_TRAINER, CreateThroughServer("trainer", "default")},
      {v1::ROLE_ADMIN, admin_}};
  for (const auto& [role, secret] : tokens) {
    for (const pb::MethodDescriptor* method : AllMethods()) {
      const std::string name = requests::GrpcMethodName(*method);
      const grpc::Status status = Call(*method, secret);
      SCOPED_TRACE(name + " as " + std::string(auth::RoleName(role)) + ": " + StatusText(status));
      EXPECT_NE(status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
      if (auth::Allows(role, *auth::RequiredRole(name))) {
        // Allowed: whatever the empty request gets, it is not a denial.
        EXPECT_NE(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
      } else {
        EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
        EXPECT_NE(status.error_message().find("needs role"), std::string::npos);
      }
    }
  }
}

TEST_F(Access, ARobotRecognizesButCannotUploadLearnOrDelete) {
  const std::string robot = CreateThroughServer("robot", "default");
  const std::string trainer = CreateThroughServer("trainer", "default");
  // The trainer uploads and learns; the robot recognizes with the model.
  const CliResult uploaded =
      Cli({"--token", trainer, "upload", (kExamplesDir / "breakfast.json").string()});
  ASSERT_EQ(uploaded.code(), 0) << uploaded.err;
  const CliResult learned =
      Cli({"--token", trainer, "learn", "breakfast_setting", "--topology", "star"});
  ASSERT_EQ(learned.code(), 0) << learned.err;
  ASSERT_TRUE(Recognize(robot).ok());

  const CliResult upload =
      Cli({"--token", robot, "upload", (kExamplesDir / "breakfast.json").string()});
  EXPECT_EQ(upload.code(), 7) << upload.err;
  EXPECT_NE(upload.err.find("PERMISSION_DENIED"), std::string::npos) << upload.err;
  const CliResult learn = Cli({"--token", robot, "learn", "breakfast_setting"});
  EXPECT_EQ(learn.code(), 7) << learn.err;
  const CliResult demos = Cli({"--token", trainer, "--json", "demos"});
  ASSERT_EQ(demos.code(), 0) << demos.err;
  const std::string demo_id =
      nlohmann::json::parse(demos.out)["demonstrations"][0]["id"].get<std::string>();
  EXPECT_EQ(Cli({"--token", robot, "delete-demo", demo_id}).code(), 7);
  EXPECT_EQ(Cli({"--token", robot, "delete-model", "breakfast_setting"}).code(), 7);
  EXPECT_EQ(Cli({"--token", robot, "admin", "token", "list"}).code(), 7);
  EXPECT_EQ(Cli({"--token", trainer, "admin", "token", "list"}).code(), 7);
  // Nothing the robot tried changed anything.
  EXPECT_EQ(Cli({"--token", trainer, "demo", demo_id}).code(), 0);
  EXPECT_EQ(Cli({"--token", robot, "model", "breakfast_setting"}).code(), 0);
  EXPECT_TRUE(Recognize(robot).ok());
}

// What the acceptance asks: one team's models, demonstrations, jobs,
// environments and sessions are absent for another team's tokens (NOT_FOUND,
// the same as for what never existed), over the CLI, gRPC and HTTP.
TEST_F(Access, NamespaceACannotListReadOrRecognizeWithNamespaceBsRecords) {
  const std::string fleet = CreateForAllNamespaces();
  const std::string trainer_b = CreateThroughServer("trainer", "team-b", fleet);
  const std::string robot_b = CreateThroughServer("robot", "team-b", fleet);
  const std::string trainer_a = CreateThroughServer("trainer", "team-a", fleet);
  const std::string robot_a = CreateThroughServer("robot", "team-a", fleet);
  const std::string example = (kExamplesDir / "breakfast.json").string();
  ASSERT_EQ(Cli({"--token", trainer_b, "upload", example}).code(), 0);
  const CliResult learned =
      Cli({"--token", trainer_b, "--json", "learn", "breakfast_setting", "--topology", "star"});
  ASSERT_EQ(learned.code(), 0) << learned.err;
  const std::string job_id = nlohmann::json::parse(learned.out)["id"].get<std::string>();
  const CliResult demos_b = Cli({"--token", trainer_b, "--json", "demos"});
  ASSERT_EQ(demos_b.code(), 0) << demos_b.err;
  const nlohmann::json demos_b_json = nlohmann::json::parse(demos_b.out);
  ASSERT_EQ(demos_b_json["demonstrations"].size(), 2u);
  EXPECT_EQ(demos_b_json["demonstrations"][0]["namespace"], "team-b");
  const std::string demo_id = demos_b_json["demonstrations"][0]["id"].get<std::string>();
  ASSERT_EQ(Cli({"--token", trainer_b, "put-env", (kExamplesDir / "env" / "lab_map.json").string(),
                 "--name", "lab"})
                .code(),
            0);

  // Team B sees its own.
  const auto recognize = [&](const std::string& secret, const std::vector<std::string>& categories,
                             v1::RecognizeResponse& response) {
    grpc::ClientContext context;
    SetDeadline(context);
    context.AddMetadata("authorization", "Bearer " + secret);
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
    for (const std::string& category : categories) request.add_categories(category);
    return recognition().Recognize(&context, request, &response);
  };
  v1::RecognizeResponse seen_by_b;
  ASSERT_TRUE(recognize(robot_b, {"breakfast_setting"}, seen_by_b).ok());
  ASSERT_EQ(seen_by_b.instances_size(), 1);
  EXPECT_EQ(Cli({"--token", robot_b, "model", "breakfast_setting"}).code(), 0);

  // Team A sees none of it: listings are empty, reads are NOT_FOUND.
  const CliResult models_a = Cli({"--token", robot_a, "--json", "models"});
  ASSERT_EQ(models_a.code(), 0) << models_a.err;
  EXPECT_TRUE(nlohmann::json::parse(models_a.out)["models"].empty()) << models_a.out;
  const CliResult demos_a = Cli({"--token", trainer_a, "--json", "demos"});
  ASSERT_EQ(demos_a.code(), 0) << demos_a.err;
  EXPECT_TRUE(nlohmann::json::parse(demos_a.out)["demonstrations"].empty()) << demos_a.out;
  const CliResult envs_a = Cli({"--token", robot_a, "--json", "envs"});
  ASSERT_EQ(envs_a.code(), 0) << envs_a.err;
  EXPECT_TRUE(nlohmann::json::parse(envs_a.out)["environments"].empty()) << envs_a.out;
  const CliResult model_a = Cli({"--token", robot_a, "model", "breakfast_setting"});
  EXPECT_EQ(model_a.code(), 3) << model_a.err;
  EXPECT_NE(model_a.err.find("NOT_FOUND"), std::string::npos) << model_a.err;
  EXPECT_EQ(Cli({"--token", trainer_a, "demo", demo_id}).code(), 3);
  EXPECT_EQ(Cli({"--token", trainer_a, "job", job_id}).code(), 3);
  EXPECT_EQ(Cli({"--token", trainer_a, "delete-demo", demo_id}).code(), 3);
  EXPECT_EQ(Cli({"--token", trainer_a, "delete-model", "breakfast_setting"}).code(), 3);
  EXPECT_EQ(Cli({"--token", trainer_a, "delete-env", "lab"}).code(), 3);
  v1::RecognizeResponse seen_by_a;
  const grpc::Status named = recognize(robot_a, {"breakfast_setting"}, seen_by_a);
  EXPECT_EQ(named.error_code(), grpc::StatusCode::NOT_FOUND) << StatusText(named);
  EXPECT_NE(named.error_message().find("categories[0]"), std::string::npos);
  ASSERT_TRUE(recognize(robot_a, {}, seen_by_a).ok());  // every model of team A: none
  EXPECT_EQ(seen_by_a.instances_size(), 0);
  // A search session: team B may start one on its model and map, team A
  // may neither start the same nor read B's.
  const auto search = v1::SearchService::NewStub(channel());
  const auto start = [&](const std::string& secret, v1::SearchSession& session) {
    grpc::ClientContext context;
    SetDeadline(context);
    context.AddMetadata("authorization", "Bearer " + secret);
    v1::StartSearchRequest request;
    request.add_categories("breakfast_setting");
    request.set_environment("lab");
    for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
    return search->StartSearch(&context, request, &session);
  };
  v1::SearchSession session_b;
  const grpc::Status started_b = start(robot_b, session_b);
  ASSERT_TRUE(started_b.ok()) << StatusText(started_b);
  EXPECT_EQ(session_b.namespace_(), "team-b");
  v1::SearchSession session_a;
  const grpc::Status started_a = start(robot_a, session_a);
  EXPECT_EQ(started_a.error_code(), grpc::StatusCode::NOT_FOUND) << StatusText(started_a);
  {
    grpc::ClientContext context;
    SetDeadline(context);
    context.AddMetadata("authorization", "Bearer " + robot_a);
    v1::GetSearchRequest request;
    request.set_session_id(session_b.id());
    const grpc::Status read = search->GetSearch(&context, request, &session_a);
    EXPECT_EQ(read.error_code(), grpc::StatusCode::NOT_FOUND) << StatusText(read);
  }
  // HTTP answers the same.
  httplib::Client web("127.0.0.1", server().http_port());
  const httplib::Headers as_a = {{"Authorization", "Bearer " + robot_a}};
  const auto get_a = web.Post("/v1/ModelService/GetModel", as_a, R"({"name": "breakfast_setting"})",
                              "application/json");
  ASSERT_TRUE(get_a);
  EXPECT_EQ(get_a->status, 404) << get_a->body;
  const auto list_a = web.Post("/v1/ModelService/ListModels", as_a, "{}", "application/json");
  ASSERT_TRUE(list_a);
  EXPECT_EQ(list_a->status, 200) << list_a->body;
  EXPECT_EQ(list_a->body.find("breakfast_setting"), std::string::npos) << list_a->body;

  // Team A's own model of the same name starts at version 1 and leaves B's alone.
  ASSERT_EQ(Cli({"--token", trainer_a, "upload", example}).code(), 0);
  const CliResult learned_a =
      Cli({"--token", trainer_a, "--json", "learn", "breakfast_setting", "--topology", "star"});
  ASSERT_EQ(learned_a.code(), 0) << learned_a.err;
  const CliResult model_json_a = Cli({"--token", robot_a, "--json", "model", "breakfast_setting"});
  ASSERT_EQ(model_json_a.code(), 0) << model_json_a.err;
  EXPECT_EQ(nlohmann::json::parse(model_json_a.out)["version"], "1");
  EXPECT_EQ(nlohmann::json::parse(model_json_a.out)["namespace"], "team-a");
  EXPECT_EQ(Cli({"--token", trainer_b, "demo", demo_id}).code(), 0);  // B's still there
  ASSERT_TRUE(recognize(robot_b, {"breakfast_setting"}, seen_by_b).ok());
  EXPECT_EQ(seen_by_b.instances_size(), 1);
}

TEST_F(Access, ARobotTokensDetectorNoiseAppliesBeneathTheRequestsOwn) {
  const CliResult made =
      Cli({"--token", admin_, "admin", "token", "create", "--role", "robot", "--namespace",
           "default", "--position-noise", "0.03", "--angle-noise", "6"});
  ASSERT_EQ(made.code(), 0) << made.err;
  const std::string robot = Trimmed(made.out);
  const CliResult listed = Cli({"--token", admin_, "admin", "token", "list"});
  ASSERT_EQ(listed.code(), 0) << listed.err;
  EXPECT_NE(listed.out.find(IdOf(robot) + "  robot  default  noise 0.030 m, 6.0°"),
            std::string::npos)
      << listed.out;

  const std::string trainer = CreateThroughServer("trainer", "default");
  ASSERT_EQ(Cli({"--token", trainer, "upload", (kExamplesDir / "breakfast.json").string()}).code(),
            0);
  ASSERT_EQ(Cli({"--token", trainer, "learn", "breakfast_setting", "--topology", "star"}).code(),
            0);
  ASSERT_EQ(Cli({"--token", trainer, "put-env", (kExamplesDir / "env" / "lab_map.json").string(),
                 "--name", "lab"})
                .code(),
            0);
  // A search session keeps the tolerances it started with: the request's
  // declared angle over the token's noise; the position is the token's.
  const auto search = v1::SearchService::NewStub(channel());
  grpc::ClientContext context;
  SetDeadline(context);
  context.AddMetadata("authorization", "Bearer " + robot);
  v1::StartSearchRequest request;
  request.add_categories("breakfast_setting");
  request.set_environment("lab");
  request.mutable_recognition_parameters()->mutable_detector_noise()->set_angle_deg(0);
  v1::SearchSession session;
  const grpc::Status started = search->StartSearch(&context, request, &session);
  ASSERT_TRUE(started.ok()) << StatusText(started);
  const v1::DetectorNoise& noise = session.recognition_parameters().detector_noise();
  EXPECT_EQ(noise.position_m(), 0.03);
  EXPECT_TRUE(noise.has_angle_deg());
  EXPECT_EQ(noise.angle_deg(), 0);

  // Out of range on the token is refused, naming the field.
  const CliResult bad = Cli({"--token", admin_, "admin", "token", "create", "--role", "robot",
                             "--namespace", "default", "--angle-noise", "120"});
  EXPECT_EQ(bad.code(), 4) << bad.err;  // request rejected
  EXPECT_NE(bad.err.find("detector_noise.angle_deg"), std::string::npos) << bad.err;
}

TEST_F(Access, ARevokedTokenIsRefusedFromTheNextCall) {
  const std::string robot = CreateThroughServer("robot", "default");
  ASSERT_TRUE(Recognize(robot).ok());
  // Used once, so the server holds it verified in its cache.
  const CliResult revoked = Cli({"--token", admin_, "admin", "token", "revoke", IdOf(robot)});
  ASSERT_EQ(revoked.code(), 0) << revoked.err;
  EXPECT_NE(revoked.out.find("revoked"), std::string::npos) << revoked.out;
  const grpc::Status after = Recognize(robot);
  EXPECT_EQ(after.error_code(), grpc::StatusCode::UNAUTHENTICATED) << StatusText(after);
  EXPECT_NE(after.error_message().find("revoked"), std::string::npos) << after.error_message();

  // Revoked on the store behind the server's back (another replica, or an
  // operator): refused once the cache lifetime has passed, here at once.
  Disconnect();
  StopServer();
  StartServer({"--auth", "on", "--token-cache", "0"});
  const std::string second = CreateThroughServer("robot", "default");
  ASSERT_TRUE(Recognize(second).ok());
  const CliResult on_store =
      RawCli({"admin", "token", "revoke", IdOf(second), "--store", StoreUrl()});
  ASSERT_EQ(on_store.code(), 0) << on_store.err;
  EXPECT_EQ(Recognize(second).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(Recognize(admin_).ok());
}

TEST_F(Access, ATokenOverItsRateIsResourceExhaustedNamingTheLimitOverGrpcAndHttp) {
  StopServer();
  // A bucket of 3 that refills in 100 s: the fourth call is over the rate
  // however slow the machine.
  StartServer({"--auth", "on", "--http-listen", "127.0.0.1:0", "--rate-limit", "0.01",
               "--rate-burst", "3"});
  const std::string robot = CreateOnStore("robot", "default");
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(Recognize(robot).ok()) << "call " << i;
  const grpc::Status over = Recognize(robot);
  EXPECT_EQ(over.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << StatusText(over);
  for (const std::string& named : {std::string("--rate-limit"), IdOf(robot)}) {
    EXPECT_NE(over.error_message().find(named), std::string::npos) << over.error_message();
  }
  httplib::Client web("127.0.0.1", server().http_port());
  const auto refused = web.Post("/v1/ModelService/ListModels",
                                {{"Authorization", "Bearer " + robot}}, "{}", "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 429) << refused->body;
  EXPECT_NE(refused->body.find("RESOURCE_EXHAUSTED"), std::string::npos) << refused->body;
  // Another token has its own bucket.
  EXPECT_TRUE(Recognize(admin_).ok());
}

// Token ids cannot be enumerated by the answer, and a client address that
// fails token after token is throttled and logged once per burst.
TEST_F(Access, FailedTokensReadAlikeAndARunOfThemFromOneAddressIsThrottled) {
  std::string wrong_key = admin_;
  wrong_key.back() = wrong_key.back() == '0' ? '1' : '0';
  const std::string unknown = "sl_0000000000000000_" + std::string(64, '0');
  std::string for_wrong_key = Recognize(wrong_key).error_message();
  std::string for_unknown = Recognize(unknown).error_message();
  for_wrong_key.replace(for_wrong_key.find(IdOf(admin_)), IdOf(admin_).size(), "ID");
  for_unknown.replace(for_unknown.find("0000000000000000"), 16, "ID");
  EXPECT_EQ(for_wrong_key, for_unknown);

  StopServer();
  StartServer({"--auth", "on", "--http-listen", "127.0.0.1:0"});  // 20 at once, then 1 a second
  for (int i = 0; i < 20; ++i)
    ASSERT_EQ(Recognize(wrong_key).error_code(), grpc::StatusCode::UNAUTHENTICATED) << i;
  const grpc::Status throttled = Recognize(wrong_key);
  EXPECT_EQ(throttled.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << StatusText(throttled);
  EXPECT_NE(throttled.error_message().find("--auth-failure-burst"), std::string::npos)
      << throttled.error_message();
  // The address is refused before any token is looked at, over HTTP too.
  EXPECT_EQ(Recognize(admin_).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  httplib::Client web("127.0.0.1", server().http_port());
  const auto refused = web.Post("/v1/ModelService/ListModels",
                                {{"Authorization", "Bearer " + admin_}}, "{}", "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 429) << refused->body;
  // One failure a second comes back.
  EXPECT_TRUE(PollUntil([&] { return Recognize(admin_).ok(); }, Seconds(5),
                        std::chrono::milliseconds(250)));
  // 23 refusals, logged as one line (and the next burst's first line says
  // how many were left out).
  int logged = 0;
  for (const std::string& line : server().LogLines("rpc")) {
    logged += line.find("authorization: ") != std::string::npos;
  }
  EXPECT_EQ(logged, 1) << server().LogText();
}

TEST_F(Access, TokensAreListedWithoutSecretsAndTheCliTakesOneFromTheEnvironment) {
  const std::string robot = CreateThroughServer("robot", "default");
  const CliResult listed = Cli({"--token", admin_, "--json", "admin", "token", "list"});
  ASSERT_EQ(listed.code(), 0) << listed.err;
  EXPECT_EQ(listed.out.find(robot.substr(20)), std::string::npos) << "a key was listed";
  const nlohmann::json tokens = nlohmann::json::parse(listed.out)["tokens"];
  ASSERT_EQ(tokens.size(), 2u);
  EXPECT_EQ(tokens[1]["id"], IdOf(robot));
  EXPECT_EQ(tokens[1]["role"], "ROLE_ROBOT");
  EXPECT_EQ(tokens[1]["namespace"], "default");
  // What the store holds of a token is its hash, not its key.
  const CliResult dump =
      RunProgram({"/usr/bin/sqlite3", db_path().string(), ".dump tokens"}, dir());
  ASSERT_EQ(dump.code(), 0) << dump.err;
  EXPECT_NE(dump.out.find(IdOf(robot)), std::string::npos);
  EXPECT_EQ(dump.out.find(robot.substr(20)), std::string::npos);

  const CliResult without = Cli({"models"});
  EXPECT_EQ(without.code(), 7) << without.err;
  EXPECT_NE(without.err.find("UNAUTHENTICATED"), std::string::npos) << without.err;
  const CliResult from_env = RunProgram({"/usr/bin/env", "SIGHTLINE_TOKEN=" + robot, CliProgram(),
                                         "--server", server().address(), "models"},
                                        dir());
  EXPECT_EQ(from_env.code(), 0) << from_env.err;
}

// Issue 18, item 12: an admin of one namespace made tokens in any other, and
// so reached its data. Now another namespace's tokens are absent to it, and
// the tokens of every namespace are managed by a token made on the store,
// which reads no data itself.
TEST_F(Access, AnAdminManagesOnlyItsNamespacesTokensAndAnAllNamespacesAdminNoData) {
  const std::string fleet = CreateForAllNamespaces();
  const std::string lab_admin = CreateThroughServer("admin", "lab", fleet);
  const std::string lab_robot = CreateThroughServer("robot", "lab", lab_admin);
  ASSERT_FALSE(lab_robot.empty());

  const auto denied = [](const CliResult& result, const std::string& named) {
    EXPECT_EQ(result.code(), 7) << result.err;
    EXPECT_NE(result.err.find("PERMISSION_DENIED"), std::string::npos) << result.err;
    EXPECT_NE(result.err.find(named), std::string::npos) << result.err;
  };
  denied(
      Cli({"--token", admin_, "admin", "token", "create", "--role", "admin", "--namespace", "lab"}),
      "namespace default only, not of lab");
  denied(Cli({"--token", lab_admin, "admin", "token", "create", "--role", "robot", "--namespace",
              "default"}),
         "namespace lab only, not of default");
  for (const std::string& by : {lab_admin, fleet}) {
    denied(Cli({"--token", by, "admin", "token", "create", "--role", "admin", "--namespace", "*"}),
           "--all-namespaces --store");
  }

  const auto listed = [&](const std::string& by) {
    const CliResult list = Cli({"--token", by, "--json", "admin", "token", "list"});
    EXPECT_EQ(list.code(), 0) << list.err;
    std::set<std::string> ids;
    const nlohmann::json document = nlohmann::json::parse(list.out);
    for (const auto& token : document["tokens"]) {
      ids.insert(token["id"].get<std::string>());
    }
    return ids;
  };
  EXPECT_EQ(listed(admin_), (std::set<std::string>{IdOf(admin_)}));
  EXPECT_EQ(listed(lab_admin), (std::set<std::string>{IdOf(lab_admin), IdOf(lab_robot)}));
  EXPECT_EQ(listed(fleet),
            (std::set<std::string>{IdOf(admin_), IdOf(fleet), IdOf(lab_admin), IdOf(lab_robot)}));

  // Revoking another namespace's token is NOT_FOUND, worded as for an id
  // that never existed, and the token keeps working.
  const CliResult foreign = Cli({"--token", admin_, "admin", "token", "revoke", IdOf(lab_robot)});
  const CliResult unknown =
      Cli({"--token", admin_, "admin", "token", "revoke", "0123456789abcdef"});
  EXPECT_EQ(foreign.code(), 3) << foreign.err;
  EXPECT_EQ(unknown.code(), 3) << unknown.err;
  std::string unknown_wording = unknown.err;
  unknown_wording.replace(unknown_wording.find("0123456789abcdef"), 16, IdOf(lab_robot));
  EXPECT_EQ(foreign.err, unknown_wording);
  EXPECT_TRUE(Recognize(lab_robot).ok());
  ASSERT_EQ(Cli({"--token", lab_admin, "admin", "token", "revoke", IdOf(lab_robot)}).code(), 0);
  EXPECT_EQ(Recognize(lab_robot).error_code(), grpc::StatusCode::UNAUTHENTICATED);

  // The all-namespaces token calls AdminService and nothing else.
  for (const pb::MethodDescriptor* method : AllMethods()) {
    const grpc::Status status = Call(*method, fleet);
    SCOPED_TRACE(method->full_name() + ": " + StatusText(status));
    if (method->service()->name() == "AdminService") {
      EXPECT_NE(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
    } else {
      EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
      EXPECT_NE(status.error_message().find("all namespaces"), std::string::npos);
    }
  }

  // It is made on the store only, and only as an admin.
  const CliResult through_server =
      Cli({"--token", fleet, "admin", "token", "create", "--role", "admin", "--all-namespaces"});
  EXPECT_EQ(through_server.code(), 2) << through_server.err;
  EXPECT_NE(through_server.err.find("--all-namespaces"), std::string::npos) << through_server.err;
  const CliResult robot_of_all = RawCli(
      {"admin", "token", "create", "--role", "robot", "--all-namespaces", "--store", StoreUrl()});
  EXPECT_EQ(robot_of_all.code(), 2) << robot_of_all.err;
  const CliResult neither =
      RawCli({"admin", "token", "create", "--role", "robot", "--store", StoreUrl()});
  EXPECT_EQ(neither.code(), 2) << neither.err;
  EXPECT_NE(neither.err.find("--namespace"), std::string::npos) << neither.err;
}

TEST_F(Access, AuthIsOnByDefaultOffLoopbackAndOffByDefaultOnIt) {
  // On loopback alone no token is needed unless --auth on.
  StopServer();
  StartServer();
  EXPECT_TRUE(server().WaitForLog({"startup.serving", "\"auth\":\"off\""}, Seconds(5)))
      << server().LogText();
  EXPECT_TRUE(Recognize("").ok());
  Disconnect();
  StopServer();

  // On all interfaces it is on unless turned off, which is logged.
  const auto unauthenticated = [](const ServerProcess& process) {
    auto stub = v1::RecognitionService::NewStub(
        grpc::CreateChannel(process.address(), grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    SetDeadline(context);
    v1::RecognizeResponse response;
    return stub->Recognize(&context, v1::RecognizeRequest(), &response).error_code() ==
           grpc::StatusCode::UNAUTHENTICATED;
  };
  {
    ServerProcess open({.dir = dir(),
                        .db_path = db_path(),
                        .extra_args = {"--plaintext"},
                        .listen_host = "0.0.0.0"});
    EXPECT_TRUE(open.WaitForLog({"startup.serving", "\"auth\":\"on\""}, Seconds(5)))
        << open.LogText();
    EXPECT_TRUE(unauthenticated(open));
  }
  ServerProcess off({.dir = dir(),
                     .db_path = db_path(),
                     .extra_args = {"--plaintext", "--auth", "off"},
                     .listen_host = "0.0.0.0"});
  EXPECT_TRUE(off.WaitForLog({"startup.auth_off"}, Seconds(5))) << off.LogText();
  EXPECT_FALSE(unauthenticated(off));
  off.Terminate(kExitTimeout);
  StartServer();  // the fixture's, which TearDown stops and checks
}

}  // namespace
}  // namespace sightline::integration
