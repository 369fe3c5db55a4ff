// Bad input over the wire: each is answered with the documented gRPC code
// and a message that starts with the offending field's path
// (requests/validation.h), and the server goes on serving: every test ends
// with a good Recognize.

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "sightline/v1/search.grpc.pb.h"
#include "tests/integration/integration_fixture.h"

namespace sightline::integration {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class BadInput : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    UploadExamples();
    // Star: these tests are about the requests, not the topology, and the
    // default selection takes ten times longer under the sanitizers.
    const v1::Job job = LearnAndWait("breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
    ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
  }

  void TearDown() override {
    if (!HasFatalFailure()) ExpectGoodRecognizeStillWorks();
    ServerTest::TearDown();
  }

  static v1::RecognizeRequest CompleteQuery() {
    v1::RecognizeRequest request;
    for (auto& object : ExampleQuery("breakfast_complete")) *request.add_objects() = object;
    return request;
  }

  grpc::Status Recognize(const v1::RecognizeRequest& request) {
    v1::RecognizeResponse response;
    return ServerTest::Recognize(request, &response);
  }

  grpc::Status Learn(const v1::LearnRequest& request, v1::Job* job) {
    grpc::ClientContext context;
    SetDeadline(context);
    return models().Learn(&context, request, job);
  }
};

TEST_F(BadInput, NanPositionIsInvalidArgumentNamingThePosition) {
  v1::RecognizeRequest request = CompleteQuery();
  request.mutable_objects(0)->mutable_pose()->mutable_position()->set_x(kNaN);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                   "objects[0].pose.position: ");
}

TEST_F(BadInput, InfinitePositionIsInvalidArgumentNamingThePosition) {
  v1::RecognizeRequest request = CompleteQuery();
  request.mutable_objects(0)->mutable_pose()->mutable_position()->set_z(kInf);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                   "objects[0].pose.position: ");
  request = CompleteQuery();
  request.mutable_objects(4)->mutable_pose()->mutable_position()->set_y(-kInf);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                   "objects[4].pose.position: ");
}

// Issue 18, items 7 and 11: finite but huge numbers made NaN models, and
// header fields had no bound. Each is refused naming the field, and nothing
// is stored.
TEST_F(BadInput, HugeCoordinatesAndUnboundedHeaderFieldsAreRefusedNamingTheField) {
  EXPECT_RPC_ERROR(Recognize([] {
                     v1::RecognizeRequest request = CompleteQuery();
                     request.mutable_objects(1)->mutable_pose()->mutable_position()->set_x(1e308);
                     return request;
                   }()),
                   grpc::StatusCode::INVALID_ARGUMENT, "objects[1].pose.position: ");
  EXPECT_RPC_ERROR(
      Recognize([] {
        v1::RecognizeRequest request = CompleteQuery();
        request.mutable_objects(0)->mutable_pose()->mutable_position()->set_y(-10000.5);
        return request;
      }()),
      grpc::StatusCode::INVALID_ARGUMENT, "objects[0].pose.position: ");
  // 1e4 m is the bound, and still served.
  v1::RecognizeRequest far = CompleteQuery();
  for (auto& object : *far.mutable_objects()) {
    object.mutable_pose()->mutable_position()->set_x(object.pose().position().x() + 9990);
  }
  EXPECT_TRUE(Recognize(far).ok());

  const formats::DemonstrationUpload scene = SyntheticScene("bounded", 3, 2);
  const auto refused =
      [&](const std::function<void(std::vector<v1::UploadDemonstrationRequest>&)>& change,
          const std::string& field) {
        std::vector<v1::UploadDemonstrationRequest> messages = UploadMessages(scene);
        change(messages);
        v1::Demonstration response;
        EXPECT_RPC_ERROR(Upload(messages, &response), grpc::StatusCode::INVALID_ARGUMENT, field);
      };
  refused(
      [](auto& m) {
        m[1].mutable_batch()
            ->mutable_snapshots(0)
            ->mutable_objects(0)
            ->mutable_pose()
            ->mutable_position()
            ->set_z(-1e308);
      },
      "snapshots[0].objects[0].pose.position: ");
  refused(
      [](auto& m) {
        auto* type = m[0].mutable_header()->add_object_types();
        type->set_type("Cup");
        type->set_symmetry(v1::SYMMETRY_AXIAL);
        type->mutable_axis()->set_y(1e308);
      },
      "header.object_types[0].axis");
  refused(
      [](auto& m) {
        auto* type = m[0].mutable_header()->add_object_types();
        type->set_type("Cup");
        type->set_symmetry(static_cast<v1::Symmetry>(99));
      },
      "header.object_types[0].symmetry: not a Symmetry value");
  refused(
      [](auto& m) {
        m[0].mutable_header()->add_object_types()->set_type(std::string(1 << 20, 'T'));
      },
      "header.object_types[0].type: longer than 256 characters");
  refused([](auto& m) { m[0].mutable_header()->set_source(std::string(1 << 20, 's')); },
          "header.source: longer than 4096 characters");
  EXPECT_TRUE(ListDemonstrations("bounded").empty());
}

TEST_F(BadInput, ZeroOrNanQuaternionIsInvalidArgumentNamingTheOrientation) {
  v1::RecognizeRequest request = CompleteQuery();
  auto* q = request.mutable_objects(0)->mutable_pose()->mutable_orientation();
  q->set_w(0);
  q->set_x(0);
  q->set_y(0);
  q->set_z(0);
  const grpc::Status zero = Recognize(request);
  EXPECT_RPC_ERROR(zero, grpc::StatusCode::INVALID_ARGUMENT, "objects[0].pose.orientation: ");
  EXPECT_NE(zero.error_message().find("zero"), std::string::npos) << zero.error_message();

  request = CompleteQuery();
  request.mutable_objects(2)->mutable_pose()->mutable_orientation()->set_x(kNaN);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                   "objects[2].pose.orientation: ");
  // Not normalized is fine: the server normalizes.
  request = CompleteQuery();
  auto* scaled = request.mutable_objects(0)->mutable_pose()->mutable_orientation();
  scaled->set_w(scaled->w() * 3);
  scaled->set_x(scaled->x() * 3);
  scaled->set_y(scaled->y() * 3);
  scaled->set_z(scaled->z() * 3);
  EXPECT_TRUE(Recognize(request).ok());
}

TEST_F(BadInput, EmptyTypeIsInvalidArgumentNamingTheType) {
  v1::RecognizeRequest request = CompleteQuery();
  request.mutable_objects(2)->set_type("");
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT, "objects[2].type: ");

  // The same in an uploaded snapshot.
  formats::DemonstrationUpload scene = SyntheticScene("empty_type", 3, 2);
  scene.snapshots[1].mutable_objects(0)->set_type("");
  v1::Demonstration stored;
  EXPECT_RPC_ERROR(Upload(UploadMessages(scene), &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "snapshots[1].objects[0].type: ");
  EXPECT_TRUE(ListDemonstrations("empty_type").empty());
}

// Terminal escapes (ESC ]2; sets a window title, ESC [2J clears the
// screen), CR/LF forging log lines, NUL and the C1 controls are refused
// wherever free text enters: nothing stored can carry them to a terminal
// (the CLI) or a page (the console).
TEST_F(BadInput, ControlCharactersInTypesIdsAndSourcesAreInvalidArgumentNamingTheField) {
  for (const std::string& bad :
       {std::string("Cup\x1b]2;owned\x07"), std::string("Cup\x1b[2J"),
        std::string("Cup\r\nlevel=error"), std::string("Cup\0", 4), std::string("Cup\x7f"),
        std::string("Cup\xc2\x9b"
                    "2J")}) {
    v1::RecognizeRequest request = CompleteQuery();
    request.mutable_objects(1)->set_type(bad);
    EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                     "objects[1].type: contains the control character");
    request = CompleteQuery();
    request.mutable_objects(0)->set_id(bad);
    EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                     "objects[0].id: contains the control character");
  }
  formats::DemonstrationUpload scene = SyntheticScene("escapes", 3, 2);
  scene.snapshots[2].mutable_objects(1)->set_type("Plate\x1b[31m");
  v1::Demonstration stored;
  EXPECT_RPC_ERROR(Upload(UploadMessages(scene), &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "snapshots[2].objects[1].type: contains the control character U+001B");
  scene = SyntheticScene("escapes", 3, 2);
  scene.header.set_source("recorded\nlevel=error forged");
  EXPECT_RPC_ERROR(Upload(UploadMessages(scene), &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "header.source: contains the control character U+000A");
  EXPECT_TRUE(ListDemonstrations("escapes").empty());
  // A query file with one: the CLI prints the refusal, and no raw escape.
  const auto query = dir() / "escape_query.json";
  std::ofstream(query) << R"({"objects": [{"type": "Cup\u001b]2;owned\u0007", "id": "1",
    "position": [0, 0, 0], "orientation": [1, 0, 0, 0]}]})";
  const CliResult refused = Cli({"recognize", query.string()});
  EXPECT_EQ(refused.code(), 4) << refused.err;
  EXPECT_NE(refused.err.find("control character U+001B"), std::string::npos) << refused.err;
  EXPECT_EQ(refused.err.find('\x1b'), std::string::npos);
  EXPECT_EQ(refused.out.find('\x1b'), std::string::npos);
}

TEST_F(BadInput, DetectorConfidenceOutsideZeroToOneIsInvalidArgument) {
  v1::RecognizeRequest request = CompleteQuery();
  request.mutable_objects(1)->set_confidence(1.5);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT,
                   "objects[1].confidence: ");
  request = CompleteQuery();
  request.set_min_confidence(kNaN);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT, "min_confidence: ");
  request = CompleteQuery();
  request.mutable_parameters()->set_bin_size(-1);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::INVALID_ARGUMENT, "parameters.bin_size: ");
}

TEST_F(BadInput, DetectorNoiseNotFiniteNegativeOrTooLargeIsInvalidArgumentNamingTheField) {
  struct Case {
    void (*declare)(v1::DetectorNoise&);
    const char* field;
  };
  const Case cases[] = {
      {[](v1::DetectorNoise& n) { n.set_position_m(kNaN); }, "detector_noise.position_m: "},
      {[](v1::DetectorNoise& n) { n.set_position_m(-0.01); }, "detector_noise.position_m: "},
      {[](v1::DetectorNoise& n) { n.set_position_m(1.5); }, "detector_noise.position_m: "},
      {[](v1::DetectorNoise& n) { n.set_angle_deg(kInf); }, "detector_noise.angle_deg: "},
      {[](v1::DetectorNoise& n) { n.set_angle_deg(-1); }, "detector_noise.angle_deg: "},
      {[](v1::DetectorNoise& n) { n.set_angle_deg(91); }, "detector_noise.angle_deg: "},
  };
  const auto search = v1::SearchService::NewStub(channel());
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    v1::RecognizeRequest recognize = CompleteQuery();
    c.declare(*recognize.mutable_parameters()->mutable_detector_noise());
    EXPECT_RPC_ERROR(Recognize(recognize), grpc::StatusCode::INVALID_ARGUMENT,
                     std::string("parameters.") + c.field);

    v1::LearnRequest learn;
    learn.set_category("breakfast_setting");
    c.declare(*learn.mutable_parameters()->mutable_detector_noise());
    v1::Job job;
    EXPECT_RPC_ERROR(Learn(learn, &job), grpc::StatusCode::INVALID_ARGUMENT,
                     std::string("parameters.") + c.field);

    grpc::ClientContext context;
    SetDeadline(context);
    v1::PredictPosesRequest predict;
    *predict.mutable_objects() = CompleteQuery().objects();
    c.declare(*predict.mutable_parameters()->mutable_detector_noise());
    v1::PredictPosesResponse predicted;
    EXPECT_RPC_ERROR(recognition().PredictPoses(&context, predict, &predicted),
                     grpc::StatusCode::INVALID_ARGUMENT, std::string("parameters.") + c.field);

    grpc::ClientContext search_context;
    SetDeadline(search_context);
    v1::StartSearchRequest start;
    start.add_categories("breakfast_setting");
    start.set_environment("lab");
    c.declare(*start.mutable_recognition_parameters()->mutable_detector_noise());
    v1::SearchSession session;
    EXPECT_RPC_ERROR(search->StartSearch(&search_context, start, &session),
                     grpc::StatusCode::INVALID_ARGUMENT,
                     std::string("recognition_parameters.") + c.field);
  }
  // The edges are valid: 0 is an exact detector.
  v1::RecognizeRequest edges = CompleteQuery();
  edges.mutable_parameters()->mutable_detector_noise()->set_position_m(0);
  edges.mutable_parameters()->mutable_detector_noise()->set_angle_deg(90);
  EXPECT_TRUE(Recognize(edges).ok());
}

TEST_F(BadInput, AMillionObjectsInOneRecognizeIsResourceExhausted) {
  v1::RecognizeRequest request;
  request.mutable_objects()->Reserve(1'000'000);
  for (int i = 0; i < 1'000'000; ++i) {
    *request.add_objects() = Object("Clutter", std::to_string(i), 0.001 * i, 0, 0);
  }
  const grpc::Status status = Recognize(request);
  // Either the message size limit (64 MiB) or the object limit refuses it.
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << StatusText(status);
}

TEST_F(BadInput, MessageOverTheSizeLimitIsResourceExhausted) {
  v1::RecognizeRequest request = CompleteQuery();
  request.mutable_objects(0)->set_type(std::string(65 * 1024 * 1024, 'x'));
  const grpc::Status status = Recognize(request);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << StatusText(status);
}

TEST_F(BadInput, TenThousandAndOneObjectsIsResourceExhaustedNamingObjectsButTenThousandAreServed) {
  v1::RecognizeRequest request = CompleteQuery();
  while (request.objects_size() < 10'001) {
    *request.add_objects() = Object("Clutter", std::to_string(request.objects_size()),
                                    0.01 * request.objects_size(), 5, 0);
  }
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "objects: 10001 objects exceed the limit of 10000 (--max-objects)");

  request.mutable_objects()->RemoveLast();
  v1::RecognizeResponse response;
  const grpc::Status status = ServerTest::Recognize(request, &response);
  ASSERT_TRUE(status.ok()) << StatusText(status);
  ASSERT_GE(response.instances_size(), 1);
  EXPECT_GE(response.instances(0).confidence(), 0.99);
}

TEST_F(BadInput, LimitsAreSetByFlagsAndARefusalNamesTheFlag) {
  StopServer();
  StartServer({"--max-objects", "3", "--max-snapshots", "2", "--max-snapshot-objects", "2"});
  v1::RecognizeRequest request = CompleteQuery();
  while (request.objects_size() > 3) request.mutable_objects()->RemoveLast();
  EXPECT_TRUE(Recognize(request).ok());
  *request.add_objects() = Object("Clutter", "c", 1, 1, 0);
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "objects: 4 objects exceed the limit of 3 (--max-objects)");

  v1::Demonstration stored;
  EXPECT_RPC_ERROR(Upload(UploadMessages(SyntheticScene("long", 3, 2)), &stored),
                   grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "snapshots: 3 snapshots exceed the limit of 2 (--max-snapshots)");
  EXPECT_RPC_ERROR(
      Upload(UploadMessages(SyntheticScene("wide", 2, 3)), &stored),
      grpc::StatusCode::RESOURCE_EXHAUSTED,
      "snapshots[0].objects: 3 objects exceed the limit of 2 (--max-snapshot-objects)");
  EXPECT_TRUE(ListDemonstrations("long").empty());
  EXPECT_TRUE(ListDemonstrations("wide").empty());
  EXPECT_TRUE(Upload(UploadMessages(SyntheticScene("fits", 2, 2)), &stored).ok());
  StopServer();
  StartServer();  // the defaults, for TearDown's full query
}

TEST_F(BadInput, DuplicateTypeAndIdIsInvalidArgumentNamingTheSecondObject) {
  v1::RecognizeRequest request;
  *request.add_objects() = Object("Cup", "1", 0, 0, 0.8);
  *request.add_objects() = Object("Cup", "1", 1, 0, 0.8);
  const grpc::Status status = Recognize(request);
  EXPECT_RPC_ERROR(status, grpc::StatusCode::INVALID_ARGUMENT, "objects[1].id: ");
  EXPECT_NE(status.error_message().find("objects[0]"), std::string::npos) << status.error_message();

  // Unknown ids ("") may repeat, and the same id of another type is another object.
  request.mutable_objects(0)->set_id("");
  request.mutable_objects(1)->set_id("");
  *request.add_objects() = Object("Plate", "1", 0, 0, 0.75);
  *request.add_objects() = Object("Cup", "1", 0.2, 0, 0.8);
  EXPECT_TRUE(Recognize(request).ok());
}

TEST_F(BadInput,
       CategoryWithOneSnapshotUploadsButItsJobFailsWithFailedPreconditionNamingSnapshots) {
  const v1::Demonstration stored = UploadOrDie(SyntheticScene("one_snapshot", 1, 3));
  EXPECT_EQ(stored.snapshot_count(), 1);

  v1::LearnRequest request;
  request.set_category("one_snapshot");
  v1::Job job;
  ASSERT_TRUE(Learn(request, &job).ok());
  const v1::Job done = WatchToEnd(job.id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_FAILED) << done.ShortDebugString();
  EXPECT_EQ(done.error_code(), static_cast<int>(grpc::StatusCode::FAILED_PRECONDITION));
  EXPECT_TRUE(done.error_message().starts_with("snapshots: ")) << done.error_message();
  EXPECT_EQ(GetJob(job.id()).state(), v1::JOB_STATE_FAILED);

  // A failed job writes no model.
  grpc::ClientContext context;
  SetDeadline(context);
  v1::GetModelRequest get;
  get.set_name("one_snapshot");
  v1::SceneModel model;
  EXPECT_EQ(models().GetModel(&context, get, &model).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(BadInput, LearningACategoryNeverUploadedIsFailedPrecondition) {
  v1::LearnRequest request;
  request.set_category("never_uploaded");
  v1::Job job;
  EXPECT_RPC_ERROR(Learn(request, &job), grpc::StatusCode::FAILED_PRECONDITION, "category: ");
}

TEST_F(BadInput, UnknownModelInRecognizeCategoriesIsNotFoundNamingTheEntry) {
  v1::RecognizeRequest request = CompleteQuery();
  request.add_categories("kitchen");
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::NOT_FOUND, "categories[0]: ");
  request.clear_categories();
  request.add_categories("breakfast_setting");
  request.add_categories("kitchen");
  EXPECT_RPC_ERROR(Recognize(request), grpc::StatusCode::NOT_FOUND, "categories[1]: ");
  // A pinned version that does not exist.
  request.clear_categories();
  request.add_categories("breakfast_setting");
  (*request.mutable_model_versions())["breakfast_setting"] = 99;
  EXPECT_EQ(Recognize(request).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(BadInput, GetModelOfAnUnknownModelOrVersionIsNotFound) {
  for (const auto& [name, version] :
       std::vector<std::pair<std::string, int>>{{"kitchen", 0}, {"breakfast_setting", 99}}) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetModelRequest request;
    request.set_name(name);
    request.set_version(version);
    v1::SceneModel model;
    const grpc::Status status = models().GetModel(&context, request, &model);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND)
        << name << ": " << StatusText(status);
  }
  grpc::ClientContext context;
  SetDeadline(context);
  v1::GetJobRequest request;
  request.set_id("job-0000000000000000");
  v1::Job job;
  EXPECT_EQ(models().GetJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(BadInput,
       ExplicitTopologyWithAnUnknownObjectFailsTheJobWithInvalidArgumentNamingTheRelation) {
  v1::LearnRequest request;
  request.set_category("breakfast_setting");
  request.set_strategy(v1::TOPOLOGY_STRATEGY_EXPLICIT);
  auto add = [&](const std::string& a, const std::string& b) {
    auto* relation = request.add_relations();
    relation->mutable_a()->set_type(a);
    relation->mutable_a()->set_id("1");
    relation->mutable_b()->set_type(b);
    relation->mutable_b()->set_id("1");
  };
  add("Teapot", "Plate");
  add("Plate", "Cup");
  v1::Job job;
  ASSERT_TRUE(Learn(request, &job).ok());
  const v1::Job done = WatchToEnd(job.id());
  EXPECT_EQ(done.state(), v1::JOB_STATE_FAILED) << done.ShortDebugString();
  EXPECT_EQ(done.error_code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_TRUE(done.error_message().starts_with("relations[0]")) << done.error_message();
  EXPECT_NE(done.error_message().find("Teapot"), std::string::npos) << done.error_message();

  // Relations without the explicit strategy, or an empty type, are refused
  // before any job exists.
  request.set_strategy(v1::TOPOLOGY_STRATEGY_STAR);
  EXPECT_RPC_ERROR(Learn(request, &job), grpc::StatusCode::INVALID_ARGUMENT, "relations: ");
  request.set_strategy(v1::TOPOLOGY_STRATEGY_EXPLICIT);
  request.mutable_relations(1)->mutable_b()->set_type("");
  EXPECT_RPC_ERROR(Learn(request, &job), grpc::StatusCode::INVALID_ARGUMENT,
                   "relations[1].b.type: ");

  // The failed job left version 1 as the newest.
  grpc::ClientContext context;
  SetDeadline(context);
  v1::GetModelRequest get;
  get.set_name("breakfast_setting");
  v1::SceneModel model;
  ASSERT_TRUE(models().GetModel(&context, get, &model).ok());
  EXPECT_EQ(model.version(), 1);
}

TEST_F(BadInput, InvalidCategoryNamesAreInvalidArgumentInEveryRpc) {
  for (const std::string& name : {std::string("bad name"), std::string("a/b"),
                                  std::string("ünïcode"), std::string(129, 'a')}) {
    SCOPED_TRACE(name);
    formats::DemonstrationUpload scene = SyntheticScene(name, 3, 2);
    v1::Demonstration stored;
    EXPECT_RPC_ERROR(Upload(UploadMessages(scene), &stored), grpc::StatusCode::INVALID_ARGUMENT,
                     "header.category: ");

    v1::LearnRequest learn;
    learn.set_category(name);
    v1::Job job;
    EXPECT_RPC_ERROR(Learn(learn, &job), grpc::StatusCode::INVALID_ARGUMENT, "category: ");

    grpc::ClientContext list_context;
    SetDeadline(list_context);
    v1::ListDemonstrationsRequest list;
    list.set_category(name);
    v1::ListDemonstrationsResponse listed;
    EXPECT_RPC_ERROR(demos().ListDemonstrations(&list_context, list, &listed),
                     grpc::StatusCode::INVALID_ARGUMENT, "category: ");

    v1::RecognizeRequest recognize = CompleteQuery();
    recognize.add_categories(name);
    EXPECT_RPC_ERROR(Recognize(recognize), grpc::StatusCode::INVALID_ARGUMENT, "categories[0]: ");
  }
  v1::LearnRequest empty;
  v1::Job job;
  EXPECT_RPC_ERROR(Learn(empty, &job), grpc::StatusCode::INVALID_ARGUMENT, "category: ");
  EXPECT_EQ(ListDemonstrations().size(), 2u);
}

TEST_F(BadInput, MalformedPageTokensAreInvalidArgumentNamingPageToken) {
  for (const std::string& token : {std::string("zz"), std::string("abc"),
                                   std::string("not a token"), std::string(1000, 'f')}) {
    SCOPED_TRACE(token);
    {
      grpc::ClientContext context;
      SetDeadline(context);
      v1::ListDemonstrationsRequest request;
      request.set_page_token(token);
      v1::ListDemonstrationsResponse response;
      EXPECT_RPC_ERROR(demos().ListDemonstrations(&context, request, &response),
                       grpc::StatusCode::INVALID_ARGUMENT, "page_token: ");
    }
    {
      grpc::ClientContext context;
      SetDeadline(context);
      v1::ListModelsRequest request;
      request.set_page_token(token);
      v1::ListModelsResponse response;
      EXPECT_RPC_ERROR(models().ListModels(&context, request, &response),
                       grpc::StatusCode::INVALID_ARGUMENT, "page_token: ");
    }
    {
      grpc::ClientContext context;
      SetDeadline(context);
      v1::ListJobsRequest request;
      request.set_page_token(token);
      v1::ListJobsResponse response;
      EXPECT_RPC_ERROR(models().ListJobs(&context, request, &response),
                       grpc::StatusCode::INVALID_ARGUMENT, "page_token: ");
    }
  }

  // A real token of one listing is refused by another, and paging works.
  v1::ListDemonstrationsResponse first;
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListDemonstrationsRequest request;
    request.set_page_size(1);
    ASSERT_TRUE(demos().ListDemonstrations(&context, request, &first).ok());
    ASSERT_EQ(first.demonstrations_size(), 1);
    ASSERT_FALSE(first.next_page_token().empty());
  }
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListDemonstrationsRequest request;
    request.set_page_size(1);
    request.set_page_token(first.next_page_token());
    v1::ListDemonstrationsResponse second;
    ASSERT_TRUE(demos().ListDemonstrations(&context, request, &second).ok());
    ASSERT_EQ(second.demonstrations_size(), 1);
    EXPECT_NE(second.demonstrations(0).id(), first.demonstrations(0).id());
  }
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListJobsRequest request;
    request.set_page_token(first.next_page_token());
    v1::ListJobsResponse response;
    EXPECT_RPC_ERROR(models().ListJobs(&context, request, &response),
                     grpc::StatusCode::INVALID_ARGUMENT, "page_token: ");
  }
  {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::ListDemonstrationsRequest request;
    request.set_page_size(-1);
    v1::ListDemonstrationsResponse response;
    EXPECT_RPC_ERROR(demos().ListDemonstrations(&context, request, &response),
                     grpc::StatusCode::INVALID_ARGUMENT, "page_size: ");
  }
}

// Raw TCP to the gRPC port: what a port scanner, a confused HTTP client or
// a broken peer sends.
class RawConnection {
 public:
  explicit RawConnection(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ =
        fd_ >= 0 && connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
  }
  ~RawConnection() {
    if (fd_ >= 0) close(fd_);
  }
  bool connected() const { return connected_; }
  void Send(const std::string& bytes) {
    // The server may close on the first bad byte; a failed send is fine.
    (void)send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  }
  // Whatever the server answers within `timeout` (until it closes).
  std::string Receive(Seconds timeout) {
    std::string received;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char buffer[4096];
      const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      received.append(buffer, static_cast<std::size_t>(n));
    }
    return received;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

TEST_F(BadInput, GarbageBytesAndHttp1OnTheGrpcPortLeaveTheServerServing) {
  std::mt19937 random(7);
  std::string garbage(64 * 1024, '\0');
  for (char& c : garbage) c = static_cast<char>(random());
  {
    RawConnection connection(server().port());
    ASSERT_TRUE(connection.connected());
    connection.Send(garbage);
    connection.Receive(Seconds(1));
  }
  {
    RawConnection connection(server().port());
    ASSERT_TRUE(connection.connected());
    connection.Send("GET / HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
    connection.Receive(Seconds(1));
  }
  {
    // The HTTP/2 preface, then frames of nonsense.
    RawConnection connection(server().port());
    ASSERT_TRUE(connection.connected());
    connection.Send(std::string("PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n") + garbage.substr(0, 4096));
    connection.Receive(Seconds(1));
  }
  {
    // Connected and silent while others are served.
    RawConnection idle(server().port());
    ASSERT_TRUE(idle.connected());
    RawConnection closed_at_once(server().port());
    ExpectGoodRecognizeStillWorks();
  }
  EXPECT_TRUE(server().running());
}

}  // namespace
}  // namespace sightline::integration
