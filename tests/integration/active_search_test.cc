// Active search over the wire on the bundled example data: environments,
// PredictPoses, NextBestView and search sessions against the real server,
// and what each answers to bad input (the server goes on serving).

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include "formats/occupancy_map_file.h"
#include "sightline/v1/search.grpc.pb.h"
#include "tests/integration/integration_fixture.h"

// Last: its <resolv.h> defines _res, which breaks Eigen's headers above.
#include <httplib.h>

namespace sightline::integration {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// An 8 x 8 m room of 5 cm cells, origin (-4, 0): walls around, and the table
// the example breakfast stands on (around (-1.2, 3.4)) in the middle.
v1::OccupancyMap Room() {
  v1::OccupancyMap map;
  map.set_width(160);
  map.set_height(160);
  map.set_resolution(0.05);
  map.mutable_origin()->mutable_position()->set_x(-4.0);
  map.mutable_origin()->mutable_orientation()->set_w(1.0);
  std::string cells(160 * 160, '\0');
  for (int row = 0; row < 160; ++row) {
    for (int col = 0; col < 160; ++col) {
      const double x = -4.0 + (col + 0.5) * 0.05;
      const double y = (row + 0.5) * 0.05;
      const bool wall = row < 2 || col < 2 || row >= 158 || col >= 158;
      const bool table = std::abs(x + 1.2) < 0.4 && std::abs(y - 3.45) < 0.3;
      if (wall || table) cells[row * 160 + col] = 100;
    }
  }
  map.set_cells(cells);
  return map;
}

// The robot in front of the table, looking at it.
v1::RobotState InFrontOfTheTable() {
  v1::RobotState robot;
  robot.set_x(-1.2);
  robot.set_y(2.0);
  robot.set_yaw_deg(90);
  return robot;
}

std::vector<v1::ObjectObservation> Without(std::vector<v1::ObjectObservation> objects,
                                           const std::vector<std::string>& types) {
  std::erase_if(objects, [&](const v1::ObjectObservation& o) {
    return std::find(types.begin(), types.end(), o.type()) != types.end();
  });
  return objects;
}

// The frustum of search.md §2.1 with the default camera (either lens of the
// stereo pair; the server intersects them, so its views pass this too).
bool InDefaultFrustum(const v1::Pose& camera, const v1::Vector3& point) {
  const auto& q = camera.orientation();
  const Eigen::Quaterniond rotation(q.w(), q.x(), q.y(), q.z());
  const Eigen::Vector3d c(camera.position().x(), camera.position().y(), camera.position().z());
  const Eigen::Vector3d p(point.x(), point.y(), point.z());
  for (const Eigen::Vector3d& lens :
       {Eigen::Vector3d(0, -0.067, 0.04), Eigen::Vector3d(0, 0.086, 0.04)}) {
    const Eigen::Vector3d l = rotation.normalized().inverse() * (p - c) - lens;
    if (l.x() >= 0.4 && l.x() <= 1.5 && std::abs(l.y()) <= l.x() * std::tan(15 * kPi / 180) &&
        std::abs(l.z()) <= l.x() * std::tan(10 * kPi / 180))
      return true;
  }
  return false;
}

class ActiveSearch : public ServerTest {
 protected:
  void SetUp() override {
    ServerTest::SetUp();
    if (HasFatalFailure()) return;
    Connect();
    UploadExamples();
    const v1::Job job = LearnAndWait("breakfast_setting", v1::TOPOLOGY_STRATEGY_STAR);
    ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.ShortDebugString();
    v1::PutEnvironmentRequest put;
    put.mutable_environment()->set_name("room");
    *put.mutable_environment()->mutable_map() = Room();
    v1::Environment stored;
    ASSERT_TRUE(PutEnvironment(put, &stored).ok());
    ASSERT_EQ(stored.version(), 1);
  }

  void TearDown() override {
    if (!HasFatalFailure()) ExpectGoodRecognizeStillWorks();
    Disconnect();
    ServerTest::TearDown();
  }

  void Connect() {
    environments_ = v1::EnvironmentService::NewStub(channel());
    search_ = v1::SearchService::NewStub(channel());
  }
  void Disconnect() {
    environments_.reset();
    search_.reset();
    ServerTest::Disconnect();
  }

  grpc::Status PutEnvironment(const v1::PutEnvironmentRequest& request, v1::Environment* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    return environments_->PutEnvironment(&context, request, out);
  }

  grpc::Status Predict(const v1::PredictPosesRequest& request, v1::PredictPosesResponse* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    return recognition().PredictPoses(&context, request, out);
  }

  grpc::Status Nbv(const v1::NextBestViewRequest& request, v1::NextBestViewResponse* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    return recognition().NextBestView(&context, request, out);
  }

  grpc::Status Start(const v1::StartSearchRequest& request, v1::SearchSession* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    return search_->StartSearch(&context, request, out);
  }

  grpc::Status Next(const std::string& id, v1::NextBestViewResponse* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::NextViewRequest request;
    request.set_session_id(id);
    return search_->NextView(&context, request, out);
  }

  grpc::Status Report(const v1::ReportDetectionsRequest& request,
                      v1::ReportDetectionsResponse* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    return search_->ReportDetections(&context, request, out);
  }

  grpc::Status Get(const std::string& id, v1::SearchSession* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::GetSearchRequest request;
    request.set_session_id(id);
    return search_->GetSearch(&context, request, out);
  }

  grpc::Status End(const std::string& id, v1::SearchSession* out) {
    grpc::ClientContext context;
    SetDeadline(context);
    v1::EndSearchRequest request;
    request.set_session_id(id);
    return search_->EndSearch(&context, request, out);
  }

  static v1::PredictPosesRequest PredictWithout(const std::vector<std::string>& types) {
    v1::PredictPosesRequest request;
    for (auto& o : Without(ExampleQuery("breakfast_complete"), types)) *request.add_objects() = o;
    request.add_categories("breakfast_setting");
    return request;
  }

  v1::NextBestViewRequest NbvFor(const v1::PredictPosesResponse& predicted) {
    v1::NextBestViewRequest request;
    request.set_environment("room");
    *request.mutable_robot() = InFrontOfTheTable();
    *request.mutable_poses() = predicted.poses();
    return request;
  }

  v1::StartSearchRequest StartRequest(const std::vector<std::string>& missing) {
    v1::StartSearchRequest request;
    request.add_categories("breakfast_setting");
    request.set_environment("room");
    *request.mutable_robot() = InFrontOfTheTable();
    for (auto& o : Without(ExampleQuery("breakfast_complete"), missing)) *request.add_objects() = o;
    return request;
  }

  std::unique_ptr<v1::EnvironmentService::Stub> environments_;
  std::unique_ptr<v1::SearchService::Stub> search_;
};

TEST_F(ActiveSearch, PredictsOnlyTheMissingObjectsNearWhereTheyBelong) {
  v1::PredictPosesResponse response;
  ASSERT_TRUE(Predict(PredictWithout({"Cup", "Spoon"}), &response).ok());
  ASSERT_EQ(response.poses_size(), 1000);
  ASSERT_GE(response.instances_size(), 1);
  std::map<std::string, std::vector<double>> distances;
  for (const v1::PredictedPose& pose : response.poses()) {
    ASSERT_TRUE(pose.object().type() == "Cup" || pose.object().type() == "Spoon")
        << pose.ShortDebugString();
    EXPECT_EQ(pose.category(), "breakfast_setting");
    ASSERT_LT(pose.instance_index(), response.instances_size());
    for (const auto& truth : ExampleQuery("breakfast_complete")) {
      if (truth.type() != pose.object().type()) continue;
      const auto& a = pose.pose().position();
      const auto& b = truth.pose().position();
      distances[truth.type()].push_back(std::hypot(a.x() - b.x(), a.y() - b.y(), a.z() - b.z()));
    }
  }
  for (auto& [type, d] : distances) {
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    EXPECT_LT(d[d.size() / 2], 0.10) << type;
  }
  // The same seed gives the same poses.
  v1::PredictPosesResponse again;
  ASSERT_TRUE(Predict(PredictWithout({"Cup", "Spoon"}), &again).ok());
  EXPECT_EQ(again.SerializeAsString(), response.SerializeAsString());
}

TEST_F(ActiveSearch, NextBestViewLooksAtThePredictionsFromAFreeCellWithinTheLimits) {
  v1::PredictPosesResponse predicted;
  ASSERT_TRUE(Predict(PredictWithout({"Cup"}), &predicted).ok());
  v1::NextBestViewResponse view;
  ASSERT_TRUE(Nbv(NbvFor(predicted), &view).ok());
  ASSERT_TRUE(view.found()) << view.reason();
  EXPECT_EQ(view.view().object_types_size(), 1);
  EXPECT_EQ(view.view().object_types(0), "Cup");
  const v1::RobotState& robot = view.view().robot();
  EXPECT_LE(std::abs(robot.pan_deg()), 20.0 + 1e-9);
  EXPECT_GE(robot.tilt_deg(), -45.0 - 1e-9);
  EXPECT_LE(robot.tilt_deg(), 25.0 + 1e-9);
  // Clear of the table and the walls by the robot's clearance.
  EXPECT_FALSE(std::abs(robot.x() + 1.2) < 0.4 + 0.5 && std::abs(robot.y() - 3.45) < 0.3 + 0.5)
      << robot.ShortDebugString();
  int seen = 0;
  for (const v1::PredictedPose& pose : predicted.poses())
    seen += InDefaultFrustum(view.view().camera_pose(), pose.pose().position()) ? 1 : 0;
  EXPECT_GT(seen, predicted.poses_size() / 2);
  EXPECT_EQ(view.active_poses(), predicted.poses_size());
  EXPECT_GT(view.rating().utility(), 0.0);
  EXPECT_GT(view.rating().rating(), 0.0);
  EXPECT_LE(view.rating().rating(), 1.0);

  // Searched there with nothing found: the poses it covered are ruled out.
  v1::NextBestViewRequest after = NbvFor(predicted);
  *after.add_searched_views() = view.view();
  v1::NextBestViewResponse next;
  ASSERT_TRUE(Nbv(after, &next).ok());
  EXPECT_LT(next.active_poses(), predicted.poses_size());
  if (next.found()) {
    EXPECT_LT(next.rating().utility(), view.rating().utility());
  }
}

TEST_F(ActiveSearch, BadNextBestViewRequestsNameTheField) {
  v1::PredictPosesResponse predicted;
  ASSERT_TRUE(Predict(PredictWithout({"Cup"}), &predicted).ok());
  v1::NextBestViewResponse response;
  {
    auto request = NbvFor(predicted);
    request.mutable_camera()->set_fov_x_deg(0);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT,
                     "camera.fov_x_deg: ");
  }
  {
    auto request = NbvFor(predicted);
    request.mutable_camera()->set_fov_y_deg(180);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT,
                     "camera.fov_y_deg: ");
  }
  {
    auto request = NbvFor(predicted);
    request.mutable_camera()->set_near(2.0);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT, "camera.far: ");
  }
  {
    auto request = NbvFor(predicted);
    request.mutable_poses(3)->mutable_pose()->mutable_position()->set_y(kNaN);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT,
                     "poses[3].pose.position: ");
  }
  {
    auto request = NbvFor(predicted);
    request.mutable_robot()->set_yaw_deg(kNaN);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT,
                     "robot.yaw_deg: ");
  }
  {
    auto request = NbvFor(predicted);
    request.mutable_robot_model()->set_tilt_min_deg(30);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT,
                     "robot_model.tilt_max_deg: ");
  }
  {
    auto request = NbvFor(predicted);
    request.set_environment("attic");
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::NOT_FOUND, "environment: ");
  }
  {
    auto request = NbvFor(predicted);
    request.mutable_parameters()->set_orientations(0);
    EXPECT_RPC_ERROR(Nbv(request, &response), grpc::StatusCode::INVALID_ARGUMENT,
                     "parameters.orientations: ");
  }
  v1::PredictPosesResponse unused;
  auto too_many = PredictWithout({"Cup"});
  too_many.set_pose_budget(100001);
  EXPECT_RPC_ERROR(Predict(too_many, &unused), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "pose_budget: ");
  auto unknown = PredictWithout({"Cup"});
  unknown.add_categories("kitchen");
  EXPECT_RPC_ERROR(Predict(unknown, &unused), grpc::StatusCode::NOT_FOUND, "categories[1]: ");
}

TEST_F(ActiveSearch, BadMapsAreRefusedAndTheStoredOneStays) {
  v1::Environment stored;
  v1::PutEnvironmentRequest empty;
  empty.mutable_environment()->set_name("room");
  *empty.mutable_environment()->mutable_map() = Room();
  empty.mutable_environment()->mutable_map()->set_width(0);
  EXPECT_RPC_ERROR(PutEnvironment(empty, &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "environment.map: ");
  v1::PutEnvironmentRequest huge = empty;
  huge.mutable_environment()->mutable_map()->set_width(10000);
  huge.mutable_environment()->mutable_map()->set_height(10000);
  EXPECT_RPC_ERROR(PutEnvironment(huge, &stored), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "environment.map: ");
  v1::PutEnvironmentRequest short_cells = empty;
  short_cells.mutable_environment()->mutable_map()->set_width(161);
  EXPECT_RPC_ERROR(PutEnvironment(short_cells, &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "environment.map.cells: ");
  v1::PutEnvironmentRequest bad_value = empty;
  *bad_value.mutable_environment()->mutable_map() = Room();
  (*bad_value.mutable_environment()->mutable_map()->mutable_cells())[7] = char(101);
  EXPECT_RPC_ERROR(PutEnvironment(bad_value, &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "environment.map.cells[7]: ");
  v1::PutEnvironmentRequest bad_name = bad_value;
  bad_name.mutable_environment()->set_name("a room");
  EXPECT_RPC_ERROR(PutEnvironment(bad_name, &stored), grpc::StatusCode::INVALID_ARGUMENT,
                   "environment.name: ");

  grpc::ClientContext context;
  SetDeadline(context);
  v1::GetEnvironmentRequest get;
  get.set_name("room");
  get.set_include_cells(true);
  v1::Environment room;
  ASSERT_TRUE(environments_->GetEnvironment(&context, get, &room).ok());
  EXPECT_EQ(room.version(), 1);
  EXPECT_EQ(room.map().cells(), Room().cells());
}

TEST_F(ActiveSearch, ASessionFindsTheMissingObjectAndCompletes) {
  v1::SearchSession session;
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &session).ok());
  EXPECT_EQ(session.state(), v1::SEARCH_ACTIVE);
  EXPECT_FALSE(session.complete());
  EXPECT_EQ(session.model_versions().at("breakfast_setting"), 1);
  ASSERT_EQ(session.instances_size(), 1);

  const v1::ObjectObservation cup = ExampleQuery("breakfast_complete")[2];
  ASSERT_EQ(cup.type(), "Cup");
  bool complete = false;
  for (int step = 0; step < 5 && !complete; ++step) {
    v1::NextBestViewResponse view;
    ASSERT_TRUE(Next(session.id(), &view).ok());
    ASSERT_TRUE(view.found()) << view.reason();
    v1::ReportDetectionsRequest report;
    report.set_session_id(session.id());
    *report.mutable_view() = view.view();
    if (InDefaultFrustum(view.view().camera_pose(), cup.pose().position()))
      *report.add_objects() = cup;
    v1::ReportDetectionsResponse reported;
    ASSERT_TRUE(Report(report, &reported).ok());
    complete = reported.complete();
    EXPECT_EQ(reported.session().searched_views_size(), step + 1);
  }
  ASSERT_TRUE(complete);
  v1::SearchSession done;
  ASSERT_TRUE(Get(session.id(), &done).ok());
  EXPECT_EQ(done.state(), v1::SEARCH_COMPLETE);
  EXPECT_EQ(done.found_objects_size(), 6);
  // A finished search takes no more detections and plans no more views.
  v1::ReportDetectionsRequest late;
  late.set_session_id(session.id());
  *late.mutable_view() = done.searched_views(0);
  v1::ReportDetectionsResponse unused;
  EXPECT_RPC_ERROR(Report(late, &unused), grpc::StatusCode::FAILED_PRECONDITION, "session_id: ");
  v1::NextBestViewResponse no_view;
  EXPECT_RPC_ERROR(Next(session.id(), &no_view), grpc::StatusCode::FAILED_PRECONDITION,
                   "session_id: ");
}

TEST_F(ActiveSearch, SessionsAreIsolatedAndSurviveARestart) {
  v1::SearchSession a, b;
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &a).ok());
  ASSERT_TRUE(Start(StartRequest({"Cup", "Spoon"}), &b).ok());
  EXPECT_NE(a.id(), b.id());
  v1::NextBestViewResponse view;
  ASSERT_TRUE(Next(a.id(), &view).ok());
  v1::ReportDetectionsRequest report;
  report.set_session_id(a.id());
  *report.mutable_view() = view.view();
  v1::ReportDetectionsResponse reported;
  ASSERT_TRUE(Report(report, &reported).ok());

  Disconnect();
  StopServer();
  StartServer();
  Connect();
  v1::SearchSession a_again, b_again;
  ASSERT_TRUE(Get(a.id(), &a_again).ok());
  ASSERT_TRUE(Get(b.id(), &b_again).ok());
  EXPECT_EQ(a_again.searched_views_size(), 1);
  EXPECT_EQ(a_again.views_requested(), 1);
  EXPECT_EQ(b_again.searched_views_size(), 0);
  EXPECT_EQ(b_again.found_objects_size(), 4);
  // The restarted server continues the session.
  ASSERT_TRUE(Next(a.id(), &view).ok());
  ASSERT_TRUE(Get(a.id(), &a_again).ok());
  EXPECT_EQ(a_again.views_requested(), 2);

  v1::SearchSession ended;
  ASSERT_TRUE(End(b.id(), &ended).ok());
  EXPECT_EQ(ended.state(), v1::SEARCH_ENDED);
  ASSERT_TRUE(Get(a.id(), &a_again).ok());
  EXPECT_EQ(a_again.state(), v1::SEARCH_ACTIVE);
  report.set_session_id(b.id());
  EXPECT_RPC_ERROR(Report(report, &reported), grpc::StatusCode::FAILED_PRECONDITION,
                   "session_id: ");
}

TEST_F(ActiveSearch, BadSessionRequestsNameTheField) {
  v1::SearchSession session;
  v1::StartSearchRequest no_categories = StartRequest({"Cup"});
  no_categories.clear_categories();
  EXPECT_RPC_ERROR(Start(no_categories, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "categories: ");
  v1::StartSearchRequest unknown = StartRequest({"Cup"});
  unknown.add_categories("kitchen");
  EXPECT_RPC_ERROR(Start(unknown, &session), grpc::StatusCode::NOT_FOUND, "categories[1]: ");
  v1::StartSearchRequest no_env = StartRequest({"Cup"});
  no_env.set_environment("attic");
  EXPECT_RPC_ERROR(Start(no_env, &session), grpc::StatusCode::NOT_FOUND, "environment: ");
  v1::StartSearchRequest bad_camera = StartRequest({"Cup"});
  bad_camera.mutable_camera()->set_fov_x_deg(-5);
  EXPECT_RPC_ERROR(Start(bad_camera, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "camera.fov_x_deg: ");
  v1::StartSearchRequest nan_object = StartRequest({"Cup"});
  nan_object.mutable_objects(1)->mutable_pose()->mutable_orientation()->set_w(kNaN);
  EXPECT_RPC_ERROR(Start(nan_object, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "objects[1].pose.orientation: ");
  v1::StartSearchRequest flat_furniture = StartRequest({"Cup"});
  v1::StartSearchRequest bad_direct = StartRequest({"Cup"});
  bad_direct.set_direct_search(static_cast<v1::DirectSearch>(7));
  EXPECT_RPC_ERROR(Start(bad_direct, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "direct_search: ");
  flat_furniture.add_furniture()->mutable_size()->set_x(1);  // y, z: 0
  EXPECT_RPC_ERROR(Start(flat_furniture, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "furniture[0].size: ");
  v1::StartSearchRequest nan_furniture = StartRequest({"Cup"});
  v1::Furniture& table = *nan_furniture.add_furniture();
  table.mutable_size()->set_x(1);
  table.mutable_size()->set_y(1);
  table.mutable_size()->set_z(1);
  *nan_furniture.add_furniture() = table;
  nan_furniture.mutable_furniture(1)->mutable_center()->set_z(kNaN);
  EXPECT_RPC_ERROR(Start(nan_furniture, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "furniture[1].center: ");

  EXPECT_RPC_ERROR(Get("search-nonexistent", &session), grpc::StatusCode::NOT_FOUND,
                   "session_id: ");
  v1::NextBestViewResponse view;
  EXPECT_RPC_ERROR(Next("search-nonexistent", &view), grpc::StatusCode::NOT_FOUND, "session_id: ");
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &session).ok());
  v1::ReportDetectionsRequest no_view;
  no_view.set_session_id(session.id());
  v1::ReportDetectionsResponse reported;
  EXPECT_RPC_ERROR(Report(no_view, &reported), grpc::StatusCode::INVALID_ARGUMENT, "view: ");
}

// A view searched before the session started, standing at `robot` and
// looking along its heading.
v1::View DirectSearchView(const v1::RobotState& robot) {
  v1::View view;
  *view.mutable_robot() = robot;
  view.mutable_camera_pose()->mutable_position()->set_x(robot.x());
  view.mutable_camera_pose()->mutable_position()->set_y(robot.y());
  view.mutable_camera_pose()->mutable_position()->set_z(1.5);
  view.mutable_camera_pose()->mutable_orientation()->set_w(1);
  view.add_object_types("Cup");
  return view;
}

TEST_F(ActiveSearch, ASessionStartsWithTheViewsAlreadySearched) {
  v1::StartSearchRequest request = StartRequest({"Cup"});
  v1::RobotState elsewhere = InFrontOfTheTable();
  elsewhere.set_x(2.0);
  *request.add_searched_views() = DirectSearchView(InFrontOfTheTable());
  *request.add_searched_views() = DirectSearchView(elsewhere);
  v1::SearchSession started, got;
  ASSERT_TRUE(Start(request, &started).ok());
  ASSERT_TRUE(Get(started.id(), &got).ok());
  ASSERT_EQ(got.searched_views_size(), 2);
  for (int i = 0; i < 2; ++i)
    EXPECT_EQ(got.searched_views(i).SerializeAsString(),
              request.searched_views(i).SerializeAsString())
        << i;
  EXPECT_EQ(got.views_requested(), 0);

  // Reported views come after them.
  v1::ReportDetectionsRequest report;
  report.set_session_id(started.id());
  *report.mutable_view() = DirectSearchView(InFrontOfTheTable());
  v1::ReportDetectionsResponse reported;
  ASSERT_TRUE(Report(report, &reported).ok());
  EXPECT_EQ(reported.session().searched_views_size(), 3);
}

TEST_F(ActiveSearch, BadSearchedViewsAtTheStartNameTheView) {
  v1::StartSearchRequest good = StartRequest({"Cup"});
  for (int i = 0; i < 4; ++i) *good.add_searched_views() = DirectSearchView(InFrontOfTheTable());
  v1::SearchSession session;
  v1::StartSearchRequest nan_tilt = good;
  nan_tilt.mutable_searched_views(3)->mutable_robot()->set_tilt_deg(kNaN);
  EXPECT_RPC_ERROR(Start(nan_tilt, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "searched_views[3].robot.tilt_deg: ");
  v1::StartSearchRequest no_camera = good;
  no_camera.mutable_searched_views(1)->clear_camera_pose();
  EXPECT_RPC_ERROR(Start(no_camera, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "searched_views[1].camera_pose: ");
  v1::StartSearchRequest empty_type = good;
  empty_type.mutable_searched_views(0)->set_object_types(0, "");
  EXPECT_RPC_ERROR(Start(empty_type, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "searched_views[0].object_types[0]: ");
  v1::StartSearchRequest too_many = good;
  while (too_many.searched_views_size() <= 10000)
    *too_many.add_searched_views() = DirectSearchView(InFrontOfTheTable());
  EXPECT_RPC_ERROR(Start(too_many, &session), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "searched_views: ");
  EXPECT_TRUE(Start(good, &session).ok());
}

// The robot looked where the session's first NextView would send it before
// starting the session: told so, the session sends it elsewhere (or
// nowhere). Both sessions start alike (same objects, seed and robot), so
// their predictions are the same and the searched view is the only
// difference.
TEST_F(ActiveSearch, SearchedViewsGivenAtTheStartAreNotProposedAgain) {
  // Predictions only: with every prediction ruled out the direct search (on
  // by default) would plan the second view on its own hypotheses.
  v1::StartSearchRequest request = StartRequest({"Cup"});
  request.set_direct_search(v1::DIRECT_SEARCH_OFF);
  v1::SearchSession plain;
  ASSERT_TRUE(Start(request, &plain).ok());
  v1::NextBestViewResponse first;
  ASSERT_TRUE(Next(plain.id(), &first).ok());
  ASSERT_TRUE(first.found()) << first.reason();
  ASSERT_GT(first.covered_poses(), 0);

  *request.add_searched_views() = first.view();
  v1::SearchSession informed;
  ASSERT_TRUE(Start(request, &informed).ok());
  v1::NextBestViewResponse second;
  ASSERT_TRUE(Next(informed.id(), &second).ok());

  v1::SearchSession plain_after, informed_after;
  ASSERT_TRUE(Get(plain.id(), &plain_after).ok());
  ASSERT_TRUE(Get(informed.id(), &informed_after).ok());
  ASSERT_GT(plain_after.predictions_size(), 0);
  ASSERT_EQ(informed_after.predictions_size(), plain_after.predictions_size());
  for (int i = 0; i < plain_after.predictions_size(); ++i)
    ASSERT_EQ(informed_after.predictions(i).SerializeAsString(),
              plain_after.predictions(i).SerializeAsString())
        << i;

  EXPECT_EQ(first.active_poses(), plain_after.predictions_size());
  EXPECT_LT(second.active_poses(), first.active_poses());
  if (second.found()) {
    EXPECT_NE(second.view().SerializeAsString(), first.view().SerializeAsString())
        << second.view().ShortDebugString();
    EXPECT_LT(second.rating().utility(), first.rating().utility());
  }
}

// The CLI round trip a person would make: upload a map, predict from a
// query file into a poses file, ask where to look.
TEST_F(ActiveSearch, CliPutsAMapPredictsAndPlansAView) {
  const std::filesystem::path map_file = dir() / "hall.json";
  {
    std::ofstream out(map_file);
    out << formats::OccupancyMapJson(Room());
  }
  const CliResult put = Cli({"put-env", map_file.string()});
  ASSERT_EQ(put.code(), 0) << put.err;
  EXPECT_TRUE(put.out.starts_with("hall  version 1  160 x 160 cells of 0.0500 m")) << put.out;
  const CliResult envs = Cli({"envs"});
  ASSERT_EQ(envs.code(), 0) << envs.err;
  EXPECT_NE(envs.out.find("room "), std::string::npos) << envs.out;
  EXPECT_NE(envs.out.find("hall "), std::string::npos) << envs.out;

  const std::filesystem::path poses = dir() / "poses.json";
  const CliResult predict = Cli({"predict", ExampleQueryPath("breakfast_partial"), "--category",
                                 "breakfast_setting", "--out", poses.string()});
  ASSERT_EQ(predict.code(), 0) << predict.err;
  EXPECT_NE(predict.out.find("Cup#1"), std::string::npos) << predict.out;
  EXPECT_NE(predict.out.find("Spoon#1"), std::string::npos) << predict.out;
  EXPECT_EQ(predict.out.find("Plate#1 "), std::string::npos) << predict.out;
  ASSERT_TRUE(std::filesystem::exists(poses));

  const CliResult nbv = Cli({"nbv", poses.string(), "--env", "hall", "--robot", "-1.2,2.0,90"});
  ASSERT_EQ(nbv.code(), 0) << nbv.err;
  EXPECT_TRUE(nbv.out.starts_with("drive to ")) << nbv.out;
  EXPECT_NE(nbv.out.find("covers "), std::string::npos) << nbv.out;

  const CliResult unknown = Cli({"nbv", poses.string(), "--env", "attic", "--robot", "0,0,0"});
  EXPECT_EQ(unknown.code(), 3) << unknown.out;
  EXPECT_NE(unknown.err.find("environment: "), std::string::npos) << unknown.err;
  const CliResult deleted = Cli({"delete-env", "hall"});
  EXPECT_EQ(deleted.code(), 0) << deleted.err;
  EXPECT_EQ(Cli({"nbv", poses.string(), "--env", "hall", "--robot", "0,0,0"}).code(), 3);
}

// Issue 18, item 9: the CLI kept gRPC's 4 MB receive limit, so a prediction
// of the documented largest budget failed with RESOURCE_EXHAUSTED.
TEST_F(ActiveSearch, TheCliTakesAPredictionOfTheLargestBudget) {
  const std::filesystem::path poses = dir() / "poses.json";
  const CliResult predict =
      Cli({"predict", ExampleQueryPath("breakfast_partial"), "--category", "breakfast_setting",
           "--budget", "100000", "--out", poses.string()});
  ASSERT_EQ(predict.code(), 0) << predict.err;
  // Each pose is over 60 bytes as protobuf (seven doubles alone are 56): the
  // answer was above 4 MB.
  std::ifstream in(poses);
  const nlohmann::json document = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(document.is_object()) << "not JSON";
  std::size_t count = 0;
  for (const auto& [key, value] : document.items()) {
    if (value.is_array()) count += value.size();
  }
  EXPECT_GT(count * 60, std::size_t{4} << 20) << count << " poses";
}

// Nothing found yet: without the flag the session cannot guide; with it, the
// first view looks at poses where the breakfast objects were demonstrated.
TEST_F(ActiveSearch, WithDemonstratedPlacesTheFirstViewLooksWhereTheSceneWasDemonstrated) {
  v1::StartSearchRequest request = StartRequest({});
  request.clear_objects();
  // The direct search is on by default: a session that knows nothing plans its view.
  v1::SearchSession uninformed;
  ASSERT_TRUE(Start(request, &uninformed).ok());
  EXPECT_TRUE(uninformed.direct_search());
  v1::NextBestViewResponse direct;
  ASSERT_TRUE(Next(uninformed.id(), &direct).ok());
  EXPECT_TRUE(direct.direct()) << direct.reason();

  request.set_direct_search(v1::DIRECT_SEARCH_OFF);
  v1::SearchSession blind;
  ASSERT_TRUE(Start(request, &blind).ok());
  EXPECT_FALSE(blind.direct_search());
  v1::NextBestViewResponse none;
  ASSERT_TRUE(Next(blind.id(), &none).ok());
  EXPECT_FALSE(none.found());
  EXPECT_FALSE(none.direct());
  EXPECT_NE(none.reason().find("no sought scene has been recognized"), std::string::npos)
      << none.reason();

  request.clear_direct_search();
  request.set_search_demonstrated_places(true);
  v1::SearchSession informed;
  ASSERT_TRUE(Start(request, &informed).ok());
  EXPECT_TRUE(informed.search_demonstrated_places());
  v1::NextBestViewResponse view;
  ASSERT_TRUE(Next(informed.id(), &view).ok());
  ASSERT_TRUE(view.found()) << view.reason();
  EXPECT_TRUE(view.demonstrated());
  EXPECT_GT(view.covered_poses(), 0);
  v1::SearchSession after;
  ASSERT_TRUE(Get(informed.id(), &after).ok());
  ASSERT_GT(after.predictions_size(), 0);
  // Every place is a pose some snapshot of breakfast_setting recorded for
  // that very object.
  std::vector<v1::ObjectObservation> demonstrated;
  for (const auto& scene : ExampleDemonstrations())
    if (scene.header.category() == "breakfast_setting")
      for (const v1::Snapshot& snapshot : scene.snapshots)
        demonstrated.insert(demonstrated.end(), snapshot.objects().begin(),
                            snapshot.objects().end());
  for (const v1::PredictedPose& place : after.predictions()) {
    EXPECT_EQ(place.category(), "breakfast_setting");
    const auto& p = place.pose().position();
    EXPECT_TRUE(std::any_of(demonstrated.begin(), demonstrated.end(), [&](const auto& o) {
      const auto& q = o.pose().position();
      return o.type() == place.object().type() && o.id() == place.object().id() &&
             std::abs(p.x() - q.x()) + std::abs(p.y() - q.y()) + std::abs(p.z() - q.z()) < 1e-9;
    })) << place.ShortDebugString();
  }
}

// A radius that fits in no frustum (or a negative one) would make a type
// unfindable: refused, naming the type.
TEST_F(ActiveSearch, AnObjectRadiusOutOfRangeIsRefusedNamingTheType) {
  v1::StartSearchRequest request = StartRequest({"Cup"});
  (*request.mutable_camera()->mutable_object_radius())["Plate"] = 0.6;  // range 0.4 .. 1.5 m
  v1::SearchSession session;
  EXPECT_RPC_ERROR(Start(request, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "camera.object_radius[Plate]: ");
  (*request.mutable_camera()->mutable_object_radius())["Plate"] = -0.1;
  EXPECT_RPC_ERROR(Start(request, &session), grpc::StatusCode::INVALID_ARGUMENT,
                   "camera.object_radius[Plate]: ");
  (*request.mutable_camera()->mutable_object_radius())["Plate"] = 0.12;
  EXPECT_TRUE(Start(request, &session).ok());
}

TEST_F(ActiveSearch, AnIdleSessionExpires) {
  StopServer();
  StartServer({"--session-timeout", "1"});
  Connect();
  v1::SearchSession session;
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &session).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  v1::NextBestViewResponse view;
  EXPECT_RPC_ERROR(Next(session.id(), &view), grpc::StatusCode::FAILED_PRECONDITION,
                   "session_id: ");
  v1::SearchSession expired;
  ASSERT_TRUE(Get(session.id(), &expired).ok());
  EXPECT_EQ(expired.state(), v1::SEARCH_EXPIRED);
}

// Every PutEnvironment stores a whole map: beyond --environment-versions
// the oldest go, but not the one a session in progress plans on, which
// still plans until it ends.
TEST_F(ActiveSearch, OldEnvironmentVersionsGoButNotOneASessionPlansOn) {
  StopServer();
  StartServer({"--environment-versions", "2"});
  Connect();
  v1::SearchSession session;
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &session).ok());
  ASSERT_EQ(session.environment_version(), 1);
  v1::PutEnvironmentRequest put;
  put.mutable_environment()->set_name("room");
  *put.mutable_environment()->mutable_map() = Room();
  for (int version = 2; version <= 4; ++version) {
    v1::Environment stored;
    ASSERT_TRUE(PutEnvironment(put, &stored).ok());
    ASSERT_EQ(stored.version(), version);
  }
  const auto kept = [&] {
    std::vector<int64_t> versions;
    for (int64_t version = 1; version <= 5; ++version) {
      grpc::ClientContext context;
      SetDeadline(context);
      v1::GetEnvironmentRequest request;
      request.set_name("room");
      request.set_version(version);
      v1::Environment found;
      if (environments_->GetEnvironment(&context, request, &found).ok())
        versions.push_back(version);
    }
    return versions;
  };
  EXPECT_EQ(kept(), (std::vector<int64_t>{1, 3, 4}));
  v1::NextBestViewResponse view;
  EXPECT_TRUE(Next(session.id(), &view).ok()) << "the session's map went";

  v1::SearchSession ended;
  ASSERT_TRUE(End(session.id(), &ended).ok());
  v1::Environment fifth;
  ASSERT_TRUE(PutEnvironment(put, &fifth).ok());
  EXPECT_EQ(kept(), (std::vector<int64_t>{4, 5}));
}

// A robot fleet (or a client in a loop) cannot fill the store with active
// sessions: beyond --max-sessions StartSearch is refused naming the flag,
// an ended session frees its place, and /metrics counts the active ones.
TEST_F(ActiveSearch, TheActiveSessionsOfANamespaceAreCappedAndCounted) {
  StopServer();
  StartServer({"--max-sessions", "2", "--http-listen", "127.0.0.1:0"});
  Connect();
  v1::SearchSession a, b, refused;
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &a).ok());
  ASSERT_TRUE(Start(StartRequest({"Cup"}), &b).ok());
  EXPECT_RPC_ERROR(Start(StartRequest({"Cup"}), &refused), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "session: namespace default has 2 active search sessions, the limit "
                   "(--max-sessions)");
  httplib::Client web("127.0.0.1", server().http_port());
  const auto metrics = web.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find("\nsightline_search_sessions_active 2\n"), std::string::npos)
      << metrics->body;

  v1::SearchSession ended;
  ASSERT_TRUE(End(a.id(), &ended).ok());
  v1::SearchSession c;
  EXPECT_TRUE(Start(StartRequest({"Cup"}), &c).ok());
}

}  // namespace
}  // namespace sightline::integration
