// The HTTP/JSON API against the gRPC API: one scenario that calls every
// method of every sightline.v1 service (good requests and bad ones) runs on
// two fresh servers, one driven over gRPC and one over HTTP/JSON, and every
// answer (status code, message, response messages) must be the same once
// what differs between any two runs (ids, timestamps, measured times) is
// cleared. Also: /healthz, /readyz, /metrics, the HTTP error model, limits,
// and the curl examples of docs/http.md.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "requests/http_transcoder.h"
#include "server/forwarded_call.h"
#include "sightline/v1/admin.pb.h"
#include "sightline/v1/search.pb.h"
#include "tests/integration/integration_fixture.h"
#include "tests/support/build_paths.h"

namespace sightline::integration {
namespace {

using testing::ExamplesDir;
using testing::SourceDir;

namespace pb = google::protobuf;

// One call's answer, whatever the transport.
struct Answer {
  grpc::StatusCode code = grpc::StatusCode::UNKNOWN;
  std::string message;
  std::vector<std::string> responses;  // serialized
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual Answer Call(const pb::MethodDescriptor& method,
                      const std::vector<const pb::Message*>& requests) = 0;
};

class GrpcTransport final : public Transport {
 public:
  explicit GrpcTransport(std::shared_ptr<grpc::Channel> channel) : stub_(std::move(channel)) {}
  Answer Call(const pb::MethodDescriptor& method,
              const std::vector<const pb::Message*>& requests) override {
    server::ForwardedCall call(stub_, requests::GrpcMethodName(method), {},
                               std::chrono::system_clock::now() + std::chrono::seconds(120));
    for (const pb::Message* request : requests) {
      if (!call.Write(request->SerializeAsString())) break;
    }
    call.WritesDone();
    Answer answer;
    std::string bytes;
    while (call.Read(bytes)) answer.responses.push_back(bytes);
    const grpc::Status status = call.Finish();
    answer.code = status.error_code();
    answer.message = status.error_message();
    return answer;
  }

 private:
  grpc::GenericStub stub_;
};

std::unique_ptr<pb::Message> NewMessage(const pb::Descriptor& type) {
  return std::unique_ptr<pb::Message>(
      pb::MessageFactory::generated_factory()->GetPrototype(&type)->New());
}

std::string ToJson(const pb::Message& message) {
  std::string json;
  EXPECT_TRUE(pb::util::MessageToJsonString(message, &json).ok());
  return json;
}

std::string FromJson(const pb::Descriptor& type, const std::string& json) {
  std::unique_ptr<pb::Message> message = NewMessage(type);
  const auto parsed = pb::util::JsonStringToMessage(json, message.get());
  EXPECT_TRUE(parsed.ok()) << parsed.message() << " in " << json.substr(0, 300);
  return message->SerializeAsString();
}

class HttpTransport final : public Transport {
 public:
  explicit HttpTransport(int port) : client_("127.0.0.1", port) {
    client_.set_read_timeout(std::chrono::seconds(120));
  }
  Answer Call(const pb::MethodDescriptor& method,
              const std::vector<const pb::Message*>& requests) override {
    std::string body;
    if (method.client_streaming()) {
      body = "[";
      for (size_t i = 0; i < requests.size(); ++i) body += (i ? "," : "") + ToJson(*requests[i]);
      body += "]";
    } else {
      body = ToJson(*requests.at(0));
    }
    const std::string path = "/v1/" + method.service()->name() + "/" + method.name();
    auto result = client_.Post(path.c_str(), body, "application/json");
    Answer answer;
    if (!result) {
      ADD_FAILURE() << path << ": no HTTP answer (" << httplib::to_string(result.error()) << ")";
      return answer;
    }
    if (result->status != 200) {
      const auto error = nlohmann::json::parse(result->body, nullptr, false);
      EXPECT_TRUE(error.is_object()) << result->body;
      if (!error.is_object()) return answer;
      answer.code = static_cast<grpc::StatusCode>(error.value("code", 2));
      answer.message = error.value("message", "");
      EXPECT_EQ(error.value("status", ""),
                nlohmann::json::parse(requests::ErrorJson({answer.code, ""})).value("status", ""));
      EXPECT_EQ(result->status, requests::HttpStatusFor(answer.code)) << result->body;
      return answer;
    }
    answer.code = grpc::StatusCode::OK;
    if (!method.server_streaming()) {
      EXPECT_EQ(result->get_header_value("Content-Type"), "application/json");
      answer.responses.push_back(FromJson(*method.output_type(), result->body));
      return answer;
    }
    EXPECT_EQ(result->get_header_value("Content-Type"), "application/x-ndjson");
    std::istringstream lines(result->body);
    for (std::string line; std::getline(lines, line);) {
      const auto parsed = nlohmann::json::parse(line, nullptr, false);
      if (parsed.is_object() && parsed.contains("error")) {
        answer.code = static_cast<grpc::StatusCode>(parsed["error"].value("code", 2));
        answer.message = parsed["error"].value("message", "");
        continue;
      }
      answer.responses.push_back(FromJson(*method.output_type(), line));
    }
    return answer;
  }

 private:
  httplib::Client client_;
};

bool Varies(const pb::FieldDescriptor& field) {
  const std::string& name = field.name();
  static const std::set<std::string> kNames = {
      "id",         "sha256",   "brief_report", "best_cost", "page_token", "next_page_token",
      "duration_s", "search_s", "message",      "secret"};
  auto ends = [&](std::string_view suffix) { return name.ends_with(suffix); };
  return kNames.contains(name) || ends("_id") || ends("_ids") || ends("_us") || ends("_at") ||
         (field.message_type() != nullptr &&
          (field.message_type()->full_name() == "google.protobuf.Timestamp" ||
           field.message_type()->full_name() == "google.protobuf.Duration"));
}

// Clears what differs between two runs of the same scenario.
void Normalize(pb::Message& message) {
  const pb::Reflection& reflection = *message.GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  reflection.ListFields(message, &fields);
  for (const pb::FieldDescriptor* field : fields) {
    if (Varies(*field)) {
      reflection.ClearField(&message, field);
      continue;
    }
    if (field->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) continue;
    if (field->is_repeated()) {
      for (int i = 0; i < reflection.FieldSize(message, field); ++i)
        Normalize(*reflection.MutableRepeatedMessage(&message, field, i));
    } else {
      Normalize(*reflection.MutableMessage(&message, field));
    }
  }
}

// What one scenario saw, step by step, and which methods it called.
struct Transcript {
  std::vector<std::string> steps;
  std::set<std::string> methods;
};

class Scenario {
 public:
  explicit Scenario(Transport& transport) : transport_(transport) {}

  // Calls Service/Method; records the answer (only the last response of a
  // stream if `last_only`); returns the responses, parsed.
  std::vector<std::unique_ptr<pb::Message>> Step(const std::string& service,
                                                 const std::string& method,
                                                 std::vector<const pb::Message*> requests,
                                                 bool last_only = false) {
    const pb::MethodDescriptor* descriptor = pb::DescriptorPool::generated_pool()->FindMethodByName(
        "sightline.v1." + service + "." + method);
    EXPECT_NE(descriptor, nullptr) << service << "/" << method;
    if (descriptor == nullptr) return {};
    transcript_.methods.insert(descriptor->full_name());
    const Answer answer = transport_.Call(*descriptor, requests);
    std::string step = service + "/" + method + " -> " +
                       std::to_string(static_cast<int>(answer.code)) + " " + answer.message;
    std::vector<std::unique_ptr<pb::Message>> parsed;
    for (const std::string& bytes : answer.responses) {
      parsed.push_back(NewMessage(*descriptor->output_type()));
      EXPECT_TRUE(parsed.back()->ParseFromString(bytes));
    }
    for (size_t i = last_only && !parsed.empty() ? parsed.size() - 1 : 0; i < parsed.size(); ++i) {
      std::unique_ptr<pb::Message> normalized(parsed[i]->New());
      normalized->CopyFrom(*parsed[i]);
      Normalize(*normalized);
      std::string text;
      pb::TextFormat::PrintToString(*normalized, &text);
      step += "\n" + text;
    }
    transcript_.steps.push_back(step);
    return parsed;
  }
  template <typename Response>
  Response One(const std::string& service, const std::string& method, const pb::Message& request) {
    auto responses = Step(service, method, {&request});
    Response response;
    if (!responses.empty()) response.CopyFrom(*responses.back());
    return response;
  }

  Transcript Run();

 private:
  Transport& transport_;
  Transcript transcript_;
};

v1::OccupancyMap Room() {
  v1::OccupancyMap map;
  map.set_width(120);
  map.set_height(120);
  map.set_resolution(0.05);
  map.mutable_origin()->mutable_position()->set_x(-3.0);
  map.mutable_origin()->mutable_orientation()->set_w(1.0);
  std::string cells(120 * 120, '\0');
  for (int row = 0; row < 120; ++row) {
    for (int col = 0; col < 120; ++col) {
      if (row < 2 || col < 2 || row >= 118 || col >= 118) cells[row * 120 + col] = 100;
    }
  }
  map.set_cells(cells);
  return map;
}

Transcript Scenario::Run() {
  const v1::ListDemonstrationsRequest all_demos;
  const v1::LearnRequest empty_learn;
  const v1::ListJobsRequest all_jobs;
  const v1::ListModelsRequest all_models;
  const v1::ListEnvironmentsRequest all_environments;
  const v1::ListTokensRequest all_tokens;
  const v1::RevokeTokenRequest no_token;
  // Demonstrations.
  std::string first_demo;
  for (const auto& scene : ExampleDemonstrations()) {
    const auto messages = UploadMessages(scene);
    std::vector<const pb::Message*> requests;
    for (const auto& m : messages) requests.push_back(&m);
    auto stored = Step("DemonstrationService", "UploadDemonstration", requests);
    if (first_demo.empty() && !stored.empty())
      first_demo = static_cast<const v1::Demonstration&>(*stored.back()).id();
  }
  v1::UploadDemonstrationRequest headerless;
  headerless.mutable_batch();
  Step("DemonstrationService", "UploadDemonstration", {&headerless});
  Step("DemonstrationService", "ListDemonstrations", {&all_demos});
  v1::GetDemonstrationRequest get_demo;
  get_demo.set_id(first_demo);
  get_demo.set_include_snapshots(true);
  Step("DemonstrationService", "GetDemonstration", {&get_demo});
  get_demo.set_id("no-such-demonstration");
  Step("DemonstrationService", "GetDemonstration", {&get_demo});

  // Learning.
  v1::LearnRequest learn;
  learn.set_category("breakfast_setting");
  learn.set_strategy(v1::TOPOLOGY_STRATEGY_STAR);
  const auto job = One<v1::Job>("ModelService", "Learn", learn);
  Step("ModelService", "Learn", {&empty_learn});
  v1::WatchJobRequest watch;
  watch.set_id(job.id());
  Step("ModelService", "WatchJob", {&watch}, /*last_only=*/true);
  v1::GetJobRequest get_job;
  get_job.set_id(job.id());
  Step("ModelService", "GetJob", {&get_job});
  Step("ModelService", "ListJobs", {&all_jobs});
  v1::CancelJobRequest cancel;
  cancel.set_id(job.id());
  Step("ModelService", "CancelJob", {&cancel});

  // Models.
  Step("ModelService", "ListModels", {&all_models});
  v1::GetModelRequest get_model;
  get_model.set_name("breakfast_setting");
  get_model.set_view(v1::MODEL_VIEW_FULL);
  Step("ModelService", "GetModel", {&get_model});
  get_model.set_name("no_such_model");
  Step("ModelService", "GetModel", {&get_model});
  v1::ExportModelRequest export_model;
  export_model.set_name("breakfast_setting");
  auto exported = One<v1::SceneModel>("ModelService", "ExportModel", export_model);
  v1::ImportModelRequest import_model;
  *import_model.mutable_model() = exported;
  import_model.mutable_model()->set_name("breakfast_copy");
  Step("ModelService", "ImportModel", {&import_model});

  // Recognition and prediction.
  v1::RecognizeRequest recognize;
  for (const auto& o : ExampleQuery("breakfast_complete")) *recognize.add_objects() = o;
  recognize.set_max_instances_per_category(-1);
  Step("RecognitionService", "Recognize", {&recognize});
  v1::RecognizeRequest bad = recognize;
  bad.mutable_objects(0)->mutable_pose()->mutable_position()->set_x(
      std::numeric_limits<double>::quiet_NaN());
  Step("RecognitionService", "Recognize", {&bad});
  v1::PredictPosesRequest predict;
  for (const auto& o : ExampleQuery("breakfast_complete")) {
    if (o.type() != "Cup") *predict.add_objects() = o;
  }
  predict.set_pose_budget(200);
  predict.set_seed(7);
  const auto predicted =
      One<v1::PredictPosesResponse>("RecognitionService", "PredictPoses", predict);

  // Environments, next-best-view, search sessions.
  v1::PutEnvironmentRequest put_env;
  put_env.mutable_environment()->set_name("room");
  *put_env.mutable_environment()->mutable_map() = Room();
  Step("EnvironmentService", "PutEnvironment", {&put_env});
  v1::GetEnvironmentRequest get_env;
  get_env.set_name("room");
  Step("EnvironmentService", "GetEnvironment", {&get_env});
  Step("EnvironmentService", "ListEnvironments", {&all_environments});
  v1::RobotState robot;
  robot.set_x(-1.0);
  robot.set_y(1.0);
  robot.set_yaw_deg(90);
  v1::NextBestViewRequest nbv;
  nbv.set_environment("room");
  *nbv.mutable_robot() = robot;
  *nbv.mutable_poses() = predicted.poses();
  Step("RecognitionService", "NextBestView", {&nbv});
  v1::StartSearchRequest start;
  start.add_categories("breakfast_setting");
  start.set_environment("room");
  *start.mutable_robot() = robot;
  start.set_seed(3);
  *start.mutable_objects() = predict.objects();
  const auto session = One<v1::SearchSession>("SearchService", "StartSearch", start);
  v1::NextViewRequest next_view;
  next_view.set_session_id(session.id());
  const auto view = One<v1::NextBestViewResponse>("SearchService", "NextView", next_view);
  v1::ReportDetectionsRequest report;
  report.set_session_id(session.id());
  *report.mutable_view() = view.view();
  Step("SearchService", "ReportDetections", {&report});
  v1::GetSearchRequest get_search;
  get_search.set_session_id(session.id());
  Step("SearchService", "GetSearch", {&get_search});
  v1::EndSearchRequest end_search;
  end_search.set_session_id(session.id());
  Step("SearchService", "EndSearch", {&end_search});
  get_search.set_session_id("no-such-session");
  Step("SearchService", "GetSearch", {&get_search});

  // Tokens (auth is off on loopback: every caller is an admin).
  v1::CreateTokenRequest create_token;
  create_token.set_role(v1::ROLE_ROBOT);
  Step("AdminService", "CreateToken", {&create_token});  // no namespace
  create_token.set_namespace_("lab");
  create_token.set_description("robot 1");
  const auto created = One<v1::CreateTokenResponse>("AdminService", "CreateToken", create_token);
  Step("AdminService", "ListTokens", {&all_tokens});
  v1::RevokeTokenRequest revoke;
  revoke.set_id(created.token().id());
  Step("AdminService", "RevokeToken", {&revoke});
  Step("AdminService", "RevokeToken", {&revoke});  // twice: no error
  Step("AdminService", "ListTokens", {&all_tokens});
  Step("AdminService", "RevokeToken", {&no_token});

  // Deletions.
  v1::DeleteModelRequest delete_model;
  delete_model.set_name("breakfast_copy");
  Step("ModelService", "DeleteModel", {&delete_model});
  Step("ModelService", "DeleteModel", {&delete_model});
  v1::DeleteEnvironmentRequest delete_env;
  delete_env.set_name("room");
  Step("EnvironmentService", "DeleteEnvironment", {&delete_env});
  v1::DeleteDemonstrationRequest delete_demo;
  delete_demo.set_id(first_demo);
  Step("DemonstrationService", "DeleteDemonstration", {&delete_demo});
  Step("DemonstrationService", "ListDemonstrations", {&all_demos});
  return transcript_;
}

class HttpApi : public ::testing::Test {
 protected:
  // A write to a connection the server already closed (a body over the
  // limit is refused before it is read) must fail, not raise SIGPIPE.
  void SetUp() override { std::signal(SIGPIPE, SIG_IGN); }

  std::unique_ptr<ServerProcess> Start(const std::filesystem::path& db,
                                       std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--http-listen", "127.0.0.1:0", "--shutdown-grace", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto server = std::make_unique<ServerProcess>(
        ServerProcess::Options{.dir = dir_.path(), .db_path = db, .extra_args = args});
    EXPECT_GT(server->http_port(), 0) << server->LogText();
    return server;
  }

  TempDir dir_;
};

TEST_F(HttpApi, EveryRpcAnswersOverHttpAsOverGrpc) {
  auto grpc_server = Start(dir_.path() / "grpc.db");
  auto http_server = Start(dir_.path() / "http.db");
  GrpcTransport grpc_transport(
      grpc::CreateChannel(grpc_server->address(), grpc::InsecureChannelCredentials()));
  HttpTransport http_transport(http_server->http_port());
  const Transcript over_grpc = Scenario(grpc_transport).Run();
  const Transcript over_http = Scenario(http_transport).Run();

  // Every method of every service of the API is in the scenario.
  std::set<std::string> all;
  for (const char* name :
       {"sightline/v1/admin.proto", "sightline/v1/demonstration.proto", "sightline/v1/model.proto",
        "sightline/v1/recognition.proto", "sightline/v1/search.proto"}) {
    const pb::FileDescriptor* f = pb::DescriptorPool::generated_pool()->FindFileByName(name);
    ASSERT_NE(f, nullptr) << name;
    for (int s = 0; s < f->service_count(); ++s)
      for (int m = 0; m < f->service(s)->method_count(); ++m)
        all.insert(f->service(s)->method(m)->full_name());
  }
  EXPECT_EQ(over_grpc.methods, all);

  ASSERT_EQ(over_grpc.steps.size(), over_http.steps.size());
  for (size_t i = 0; i < over_grpc.steps.size(); ++i)
    EXPECT_EQ(over_grpc.steps[i], over_http.steps[i]) << "step " << i;
  // The scenario did what it meant to: learning worked, recognition found it.
  const std::string all_steps = [&] {
    std::string joined;
    for (const auto& s : over_grpc.steps) joined += s + "\n";
    return joined;
  }();
  EXPECT_NE(all_steps.find("ModelService/WatchJob -> 0 \n"), std::string::npos);
  EXPECT_NE(all_steps.find("state: JOB_STATE_SUCCEEDED"), std::string::npos);
  EXPECT_NE(all_steps.find("RecognitionService/Recognize -> 0 \ninstances"), std::string::npos);
  EXPECT_NE(all_steps.find("RecognitionService/Recognize -> 3 objects[0].pose"), std::string::npos);
  EXPECT_NE(all_steps.find("ModelService/GetModel -> 5 "), std::string::npos);
  EXPECT_NE(all_steps.find("AdminService/CreateToken -> 3 namespace: "), std::string::npos);
  EXPECT_NE(all_steps.find("revoked: true"), std::string::npos);
}

// A SQLite store on a disk about to fill cannot take the next upload or
// model: the replica says so before the disk is full. No disk has a PiB free.
TEST_F(HttpApi, ReadyzIsNotReadyWhileTheStoresDiskHasTooLittleFree) {
  auto server = Start(dir_.path() / "s.db", {"--min-free-disk-mb", "1073741824"});
  httplib::Client client("127.0.0.1", server->http_port());
  auto readyz = client.Get("/readyz");
  ASSERT_TRUE(readyz);
  EXPECT_EQ(readyz->status, 503) << readyz->body;
  EXPECT_NE(readyz->body.find("less than 1073741824 (--min-free-disk-mb)"), std::string::npos)
      << readyz->body;
  auto healthz = client.Get("/healthz");
  ASSERT_TRUE(healthz);
  EXPECT_EQ(healthz->status, 200) << "alive, only not ready";
}

TEST_F(HttpApi, HealthReadinessAndMetrics) {
  auto server = Start(dir_.path() / "s.db");
  httplib::Client client("127.0.0.1", server->http_port());
  auto healthz = client.Get("/healthz");
  ASSERT_TRUE(healthz);
  EXPECT_EQ(healthz->status, 200);
  auto readyz = client.Get("/readyz");
  ASSERT_TRUE(readyz);
  EXPECT_EQ(readyz->status, 200) << readyz->body;

  // One gRPC and two HTTP calls of ListModels, one failed HTTP GetModel.
  auto channel = grpc::CreateChannel(server->address(), grpc::InsecureChannelCredentials());
  auto models = v1::ModelService::NewStub(channel);
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListModelsResponse listed;
    ASSERT_TRUE(models->ListModels(&context, {}, &listed).ok());
  }
  for (int i = 0; i < 2; ++i) {
    auto listed = client.Post("/v1/ModelService/ListModels", "{}", "application/json");
    ASSERT_TRUE(listed);
    EXPECT_EQ(listed->status, 200) << listed->body;
  }
  auto missing =
      client.Post("/v1/ModelService/GetModel", R"({"name":"nothing"})", "application/json");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);

  // An HTTP request is counted once its answer is written (httplib's
  // logger), so a scrape right after the 404 may come before its count.
  const std::string counted_404 =
      "sightline_http_requests_total{route=\"/v1/ModelService/GetModel\",status=\"404\"} 1\n";
  std::string text;
  std::string content_type;
  EXPECT_TRUE(PollUntil(
      [&] {
        auto metrics = client.Get("/metrics");
        if (!metrics || metrics->status != 200) return false;
        text = metrics->body;
        content_type = metrics->get_header_value("Content-Type");
        return text.find(counted_404) != std::string::npos;
      },
      Seconds(10)));
  EXPECT_TRUE(content_type.starts_with("text/plain")) << content_type;
  auto has = [&](const std::string& line) {
    EXPECT_NE(text.find(line), std::string::npos) << "missing: " << line << "\n" << text;
  };
  has("sightline_rpc_requests_total{method=\"ModelService/ListModels\",code=\"OK\","
      "transport=\"grpc\"} 1\n");
  has("sightline_rpc_requests_total{method=\"ModelService/ListModels\",code=\"OK\","
      "transport=\"http\"} 2\n");
  has("sightline_rpc_requests_total{method=\"ModelService/GetModel\",code=\"NOT_FOUND\","
      "transport=\"http\"} 1\n");
  has("sightline_rpc_duration_seconds_bucket{method=\"ModelService/ListModels\",code=\"OK\","
      "transport=\"http\",le=\"+Inf\"} 2\n");
  has("sightline_store_duration_seconds_count{operation=\"ListModels\",result=\"ok\"} 3\n");
  has("sightline_store_duration_seconds_count{operation=\"GetModel\",result=\"not_found\"}");
  has("sightline_http_requests_total{route=\"/healthz\",status=\"200\"} 1\n");
  has(counted_404);
  has("sightline_model_cache_models 0\n");
  has("sightline_planning_calls{state=\"running\"} 0\n");
  has("sightline_planning_calls{state=\"queued\"} 0\n");
  has("sightline_planning_refused_total 0\n");
  has("sightline_search_sessions_active 0\n");
  has("sightline_jobs_running 0\n");
  has("sightline_jobs_finished_total{outcome=\"succeeded\"} 0\n");
  // Under ASan its own allocator serves malloc, so glibc's heap figures are
  // near 0 there; the resident size is real in every build.
  has("\nsightline_heap_bytes{state=\"in_use\"} ");
  has("\nsightline_heap_bytes{state=\"reserved\"} ");
  const std::string resident = "\nprocess_resident_memory_bytes ";
  const size_t at = text.find(resident);
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_GT(std::strtod(text.c_str() + at + resident.size(), nullptr), 1e6);
}

TEST_F(HttpApi, ErrorsHaveTheGrpcCodeAndAJsonBody) {
  auto server = Start(dir_.path() / "s.db", {"--max-message-mb", "1"});
  httplib::Client client("127.0.0.1", server->http_port());
  auto expect_error = [&](const httplib::Result& result, int http, const std::string& status,
                          const std::string& message_start) {
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, http) << result->body;
    const auto body = nlohmann::json::parse(result->body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << result->body;
    EXPECT_EQ(body.value("status", ""), status) << result->body;
    EXPECT_TRUE(body.value("message", "").starts_with(message_start)) << result->body;
  };
  // Not JSON, wrong field, wrong type, a stream that is not an array.
  expect_error(client.Post("/v1/RecognitionService/Recognize", "{", "application/json"), 400,
               "INVALID_ARGUMENT", "body: not a RecognizeRequest in JSON");
  expect_error(
      client.Post("/v1/RecognitionService/Recognize", R"({"objectz":[]})", "application/json"), 400,
      "INVALID_ARGUMENT", "body: ");
  expect_error(client.Post("/v1/ModelService/GetModel", R"({"version":"x"})", "application/json"),
               400, "INVALID_ARGUMENT", "body: ");
  expect_error(client.Post("/v1/DemonstrationService/UploadDemonstration", R"({"header":{}})",
                           "application/json"),
               400, "INVALID_ARGUMENT", "body: UploadDemonstration takes a JSON array");
  expect_error(
      client.Post("/v1/DemonstrationService/UploadDemonstration", R"([1])", "application/json"),
      400, "INVALID_ARGUMENT", "body[0]: not a JSON object");
  // Validation is the server's own: the field is named as over gRPC.
  expect_error(client.Post("/v1/RecognitionService/Recognize",
                           R"({"objects":[{"type":"Cup","pose":{"position":{"x":"NaN"},)"
                           R"("orientation":{"w":1}}}]})",
                           "application/json"),
               400, "INVALID_ARGUMENT", "objects[0].pose");
  // A list inside a list (issue 18, item 11: `{"objects":[[]]}` answered
  // 200, as a query of no objects), in a request and in a stream element.
  expect_error(
      client.Post("/v1/RecognitionService/Recognize", R"({"objects":[[]]})", "application/json"),
      400, "INVALID_ARGUMENT", "body.objects[0]: a list inside a list");
  expect_error(
      client.Post("/v1/RecognitionService/Recognize",
                  R"({"objects":[{"type":"Cup","id":"1"},[{"type":"Cup"}]]})", "application/json"),
      400, "INVALID_ARGUMENT", "body.objects[1]: a list inside a list");
  expect_error(
      client.Post("/v1/DemonstrationService/UploadDemonstration",
                  R"([{"header":{"category":"c"}},{"batch":{"snapshots":[{"objects":[[]]}]}}])",
                  "application/json"),
      400, "INVALID_ARGUMENT", "body[1].batch.snapshots[0].objects[0]: a list inside");
  // Unknown paths and methods; GET of an RPC.
  expect_error(client.Post("/v1/ModelService/Teach", "{}", "application/json"), 404, "NOT_FOUND",
               "path: no method at '/v1/ModelService/Teach'");
  expect_error(client.Post("/v1/NoService/Learn", "{}", "application/json"), 404, "NOT_FOUND",
               "path: ");
  expect_error(client.Get("/v2/anything"), 404, "NOT_FOUND", "path: ");
  expect_error(client.Get("/v1/ModelService/ListModels"), 405, "UNIMPLEMENTED",
               "method: GET /v1/ModelService/ListModels takes POST");
  // Larger than --max-message-mb: refused before it is read.
  const std::string huge = R"({"categories":[")" + std::string(2 << 20, 'a') + R"("]})";
  expect_error(client.Post("/v1/RecognitionService/Recognize", huge, "application/json"), 413,
               "RESOURCE_EXHAUSTED", "body: larger than the server's limit of 1048576 bytes");
  // Over --max-objects: refused at the element too many, as validation
  // words it; what follows it is never decoded, malformed or not.
  std::string crowd = R"({"objects":[)";
  for (int i = 0; i <= 10000; ++i) crowd += R"({"type":"Cup"},)";
  const std::string refusal =
      "objects: more than 10000 objects exceed the limit of 10000 "
      "(--max-objects)";
  expect_error(client.Post("/v1/RecognitionService/Recognize", crowd + "{]", "application/json"),
               429, "RESOURCE_EXHAUSTED", refusal);
  crowd.back() = ']';
  expect_error(client.Post("/v1/RecognitionService/Recognize", crowd + "}", "application/json"),
               429, "RESOURCE_EXHAUSTED", refusal);
  // A POST without a body or Content-Length, as `curl -X POST` without -d
  // sends it: refused before any body is read; the answer says what to send.
  if (std::system("command -v curl >/dev/null 2>&1") == 0) {
    const std::string out = (dir_.path() / "bodiless.out").string();
    const std::string curl = "curl -s -w ' %{http_code}' --max-time 60 -X POST http://127.0.0.1:" +
                             std::to_string(server->http_port()) +
                             "/v1/ModelService/ListModels > " + out;
    ASSERT_EQ(std::system(curl.c_str()), 0);
    const std::string printed = ReadFileText(out);
    EXPECT_NE(printed.find("\"status\":\"INVALID_ARGUMENT\",\"message\":\"body: a POST needs a "
                           "body"),
              std::string::npos)
        << printed;
    EXPECT_TRUE(printed.ends_with(" 411")) << printed;
  }
  // The server is fine after all of that.
  auto listed = client.Post("/v1/ModelService/ListModels", "", "application/json");
  ASSERT_TRUE(listed);
  EXPECT_EQ(listed->status, 200) << listed->body;
  EXPECT_TRUE(server->running());
}

// The curl lines of docs/http.md, run as written against a server on the
// example data (the doc's port and file paths substituted).
TEST_F(HttpApi, TheCurlExamplesOfTheDocsWork) {
  if (std::system("command -v curl >/dev/null 2>&1") != 0) GTEST_SKIP() << "curl is not installed";
  auto server = Start(dir_.path() / "s.db");
  std::ifstream doc(SourceDir() / "docs" / "http.md");
  ASSERT_TRUE(doc) << "docs/http.md";
  std::vector<std::string> commands;
  for (std::string line; std::getline(doc, line);) {
    if (line.starts_with("curl ")) commands.push_back(line);
  }
  ASSERT_GE(commands.size(), 5u) << "docs/http.md should show curl examples";
  auto replace_all = [](std::string text, const std::string& from, const std::string& to) {
    for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
    return text;
  };
  const std::string examples = ExamplesDir().string();
  for (const std::string& written : commands) {
    std::string command =
        replace_all(written, "localhost:8080", "127.0.0.1:" + std::to_string(server->http_port()));
    command = replace_all(command, "examples/", examples + "/");
    const std::string out = (dir_.path() / "curl.out").string();
    // -sS: quiet but for errors. Error examples (-i) must show an error
    // status and body; every other line must succeed (-f).
    const bool error_example = command.find(" -i ") != std::string::npos;
    command = replace_all(command, "curl ",
                          error_example ? "curl -sS --max-time 120 " : "curl -fsS --max-time 120 ");
    const int rc = std::system(
        ("cd " + dir_.path().string() + " && { " + command + "; } > " + out + " 2>&1").c_str());
    const std::string printed = ReadFileText(out);
    EXPECT_EQ(rc, 0) << written << "\n" << printed;
    if (error_example) {
      EXPECT_TRUE(printed.starts_with("HTTP/1.1 4")) << written << "\n" << printed;
      EXPECT_NE(printed.find("\"status\":\""), std::string::npos) << printed;
    }
  }
}

}  // namespace
}  // namespace sightline::integration
