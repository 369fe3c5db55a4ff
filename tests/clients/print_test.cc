#include "clients/sightline/print.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "clients/sightline/progress.h"
#include "tests/clients/object_ref.h"

namespace sightline::cli {
namespace {

using testing::Ref;

void AddMatch(v1::SceneInstance* instance, const std::string& type, const std::string& id,
              int index) {
  auto* match = instance->add_matched_objects();
  *match->mutable_model_object() = Ref(type, id);
  match->set_input_index(index);
  *match->mutable_input_object() = Ref(type, id);
}

// Yaw about world z by `yaw_deg`.
v1::Pose Pose(double x, double y, double z, double yaw_deg) {
  v1::Pose pose;
  pose.mutable_position()->set_x(x);
  pose.mutable_position()->set_y(y);
  pose.mutable_position()->set_z(z);
  const double half = yaw_deg * std::numbers::pi / 360;
  pose.mutable_orientation()->set_w(std::cos(half));
  pose.mutable_orientation()->set_z(std::sin(half));
  return pose;
}

TEST(FormatRecognizeResponse, InstancesWithMatchesMissingAndSubInstances) {
  v1::RecognizeResponse response;
  auto* root = response.add_instances();
  root->set_category("breakfast_setting");
  root->set_model_version(3);
  root->set_ism("breakfast_setting");
  root->set_confidence(0.6667);
  root->set_coverage(4.0 / 6);
  *root->mutable_reference_pose() = Pose(-1.2, 3.4, 0.7556, 37);
  AddMatch(root, "Plate", "1", 1);
  AddMatch(root, "Knife", "1", 2);
  AddMatch(root, "Fork", "1", 3);
  AddMatch(root, "Placemat", "1", 0);
  *root->add_missing_objects() = Ref("Cup", "1");
  *root->add_missing_objects() = Ref("Spoon", "1");
  auto* sub = root->add_sub_instances();
  sub->set_category("breakfast_setting");
  sub->set_model_version(3);
  sub->set_ism("breakfast_setting_sub0");
  sub->set_confidence(1);
  sub->set_coverage(1);
  *sub->mutable_reference_pose() = Pose(-1.07, 3.49, 0.751, -90);
  AddMatch(sub, "Knife", "1", 2);
  AddMatch(sub, "Fork", "", 3);

  auto* coffee = response.add_instances();
  coffee->set_category("coffee_corner");
  coffee->set_model_version(1);
  coffee->set_ism("coffee_corner");
  coffee->set_confidence(0.25);
  coffee->set_coverage(0.25);
  *coffee->mutable_reference_pose() = Pose(0, 0, 0, 180);
  AddMatch(coffee, "Cup", "2", 7);
  *coffee->add_missing_objects() = Ref("CoffeeMachine", "1");
  *coffee->add_missing_objects() = Ref("SugarBowl", "1");
  *coffee->add_missing_objects() = Ref("MilkJug", "1");

  EXPECT_EQ(
      FormatRecognizeResponse(response),
      "breakfast_setting  version 3  confidence 66.7%  coverage 4/6\n"
      "  reference  position (-1.200, 3.400, 0.756) m  yaw 37.0°  pitch 0.0°  roll 0.0°\n"
      "  matched\n"
      "    Plate#1     ← input [1] Plate#1\n"
      "    Knife#1     ← input [2] Knife#1\n"
      "    Fork#1      ← input [3] Fork#1\n"
      "    Placemat#1  ← input [0] Placemat#1\n"
      "  missing    Cup#1, Spoon#1\n"
      "    sub-scene breakfast_setting_sub0  confidence 100.0%  coverage 2/2\n"
      "      reference  position (-1.070, 3.490, 0.751) m  yaw -90.0°  pitch 0.0°  roll 0.0°\n"
      "      matched\n"
      "        Knife#1  ← input [2] Knife#1\n"
      "        Fork     ← input [3] Fork\n"
      "\n"
      "coffee_corner  version 1  confidence 25.0%  coverage 1/4\n"
      "  reference  position (0.000, 0.000, 0.000) m  yaw 180.0°  pitch 0.0°  roll 0.0°\n"
      "  matched\n"
      "    Cup#2  ← input [7] Cup#2\n"
      "  missing    CoffeeMachine#1, SugarBowl#1, MilkJug#1\n");
}

TEST(FormatRecognizeResponse, NoInstances) {
  EXPECT_EQ(FormatRecognizeResponse({}), "no scene recognized\n");
}

TEST(FormatPose, ReadsZyxAnglesOffTheRotation) {
  v1::Pose pose;
  pose.mutable_position()->set_x(1);
  // The symmetric-object convention: local Y along world -Z, a -90° roll.
  const double half = -std::numbers::pi / 4;
  pose.mutable_orientation()->set_w(std::cos(half));
  pose.mutable_orientation()->set_x(std::sin(half));
  EXPECT_EQ(FormatPose(pose),
            "position (1.000, 0.000, 0.000) m  yaw 0.0°  pitch 0.0°  roll -90.0°");
  EXPECT_EQ(FormatPose(v1::Pose()), "position (0.000, 0.000, 0.000) m  orientation unset");
}

v1::SceneModel BreakfastModel() {
  v1::SceneModel model;
  model.set_name("breakfast_setting");
  model.set_version(2);
  model.set_job_id("job-00000000000000ab");
  model.add_demonstration_ids("demo-0000000000000001");
  model.mutable_parameters()->mutable_detector_noise()->set_position_m(0.02);
  model.mutable_parameters()->mutable_detector_noise()->set_angle_deg(4);
  const char* types[] = {"Plate", "Cup", "Knife", "Fork"};
  for (const char* type : types) {
    auto* object = model.add_objects();
    object->set_type(type);
    object->set_id("1");
    object->set_symmetry(std::string(type) == "Plate" || std::string(type) == "Cup"
                             ? v1::SYMMETRY_AXIAL
                             : v1::SYMMETRY_NONE);
  }
  auto* relation = model.add_topology();
  *relation->mutable_a() = Ref("Plate", "1");
  *relation->mutable_b() = Ref("Cup", "1");
  relation = model.add_topology();
  *relation->mutable_a() = Ref("Knife", "1");
  *relation->mutable_b() = Ref("Fork", "1");

  auto* root = model.add_isms();
  root->set_name("breakfast_setting");
  root->set_reference_object(0);
  root->set_anchor_object(2);
  root->set_parent(-1);
  root->set_leaf_count(4);
  auto* member = root->add_members();
  member->set_object(1);
  member->set_relation_count(58);
  member = root->add_members();
  member->set_sub_ism(1);
  member->set_relation_count(57);
  member = root->add_members();
  member->set_object(0);
  member->set_relation_count(60);
  auto* sub = model.add_isms();
  sub->set_name("breakfast_setting_sub0");
  sub->set_reference_object(2);
  sub->set_anchor_object(-1);
  sub->set_parent(0);
  sub->set_leaf_count(2);
  member = sub->add_members();
  member->set_object(2);
  member->set_relation_count(60);
  member = sub->add_members();
  member->set_object(3);
  member->set_relation_count(1);

  auto* summary = model.mutable_summary();
  summary->set_strategy(v1::TOPOLOGY_STRATEGY_EXPLICIT);
  summary->set_snapshot_count(60);
  summary->set_object_count(4);
  summary->set_relation_count(2);
  summary->set_ism_count(2);
  summary->set_tree_height(2);
  summary->set_stored_relation_poses(236);
  summary->set_false_positive_rate(-1);
  summary->set_false_negative_rate(0.05);
  summary->set_mean_recognition_us(-1);
  summary->set_duration_s(0.5);
  summary->set_termination("done");
  return model;
}

TEST(FormatModel, ObjectsTopologyTreeAndSummary) {
  EXPECT_EQ(FormatModel(BreakfastModel()),
            "model           breakfast_setting\n"
            "version         2\n"
            "created         -\n"
            "sha256          \n"
            "job             job-00000000000000ab\n"
            "demonstrations  demo-0000000000000001\n"
            "detector noise  0.020 m, 4.0°\n"
            "objects (4):\n"
            "  [0]  Plate#1  axial about (0, 1, 0)\n"
            "  [1]  Cup#1    axial about (0, 1, 0)\n"
            "  [2]  Knife#1  none\n"
            "  [3]  Fork#1   none\n"
            "topology (2 pairs): Plate#1:Cup#1,Knife#1:Fork#1\n"
            "ISM tree (2 ISMs):\n"
            "  breakfast_setting  reference Plate#1  anchor Knife#1  4 leaves\n"
            "  ├─ Cup#1  58 relations\n"
            "  ├─ sub-scene breakfast_setting_sub0  reference Knife#1  2 leaves  57 relations\n"
            "  │  ├─ Knife#1  60 relations\n"
            "  │  └─ Fork#1  1 relation\n"
            "  └─ Plate#1  60 relations\n"
            "summary:\n"
            "  strategy         explicit\n"
            "  snapshots        60\n"
            "  objects          4\n"
            "  relations        2\n"
            "  ISMs             2\n"
            "  tree height      2\n"
            "  relation poses   236\n"
            "  false positives  not measured\n"
            "  false negatives  5.0%\n"
            "  recognition      not measured\n"
            "  evaluations      0\n"
            "  iterations       0\n"
            "  duration         0.50 s\n"
            "  search           -\n"
            "  termination      done\n");
}

TEST(FormatModel, FixedTolerancesAreShownBesideTheNoise) {
  v1::SceneModel model = BreakfastModel();
  model.mutable_parameters()->set_bin_size(0.1);
  model.mutable_parameters()->set_max_angle_deg(30);
  EXPECT_NE(FormatModel(model).find("detector noise  0.020 m, 4.0°\n"
                                    "bin size        0.100 m\n"
                                    "max angle       30.0°\n"),
            std::string::npos);
  // A model learned before detector noise was declared has none.
  model.mutable_parameters()->clear_detector_noise();
  EXPECT_NE(FormatModel(model).find("detector noise  -\n"), std::string::npos);
}

TEST(FormatDetectorNoise, OnlyTheDeclaredFields) {
  v1::DetectorNoise noise;
  EXPECT_EQ(FormatDetectorNoise(noise), "");
  noise.set_angle_deg(0);
  EXPECT_EQ(FormatDetectorNoise(noise), "0.0°");
  noise.set_position_m(0.005);
  EXPECT_EQ(FormatDetectorNoise(noise), "0.005 m, 0.0°");
}

TEST(FormatModel, MalformedTreesAreShownNotFollowed) {
  v1::SceneModel model = BreakfastModel();
  model.mutable_isms(1)->mutable_members(1)->set_sub_ism(0);  // a cycle back to the root
  model.mutable_isms(0)->mutable_members(0)->set_object(9);   // no such object
  const std::string text = FormatModel(model);
  EXPECT_NE(text.find("├─ <object 9?>  58 relations\n"), std::string::npos) << text;
  EXPECT_NE(text.find("└─ breakfast_setting  1 relation  (already shown above)\n"),
            std::string::npos)
      << text;
}

TEST(FormatLearnSummary, TopologySelectionFiguresWithTheirTestSet) {
  v1::LearnSummary summary;
  summary.set_strategy(v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  summary.set_optimizer(v1::OPTIMIZER_SIMULATED_ANNEALING);
  summary.set_snapshot_count(600);
  summary.set_selection_snapshot_count(500);
  summary.set_object_count(6);
  summary.set_relation_count(7);
  summary.set_ism_count(3);
  summary.set_tree_height(3);
  summary.set_stored_relation_poses(412);
  summary.set_false_positive_rate(0.06);
  summary.set_false_negative_rate(0.01);
  summary.set_test_invalid(200);
  summary.set_test_valid(100);
  summary.set_mean_recognition_us(210.46);
  summary.set_evaluations(57);
  summary.set_iterations(12);
  summary.set_duration_s(4.123);
  summary.set_search_s(3.456);
  summary.set_termination("converged");
  EXPECT_EQ(FormatLearnSummary(summary),
            "  strategy         optimized\n"
            "  optimizer        annealing\n"
            "  snapshots        600 (topology selected on 500)\n"
            "  objects          6\n"
            "  relations        7\n"
            "  ISMs             3\n"
            "  tree height      3\n"
            "  relation poses   412\n"
            "  false positives  6.0% of 200 invalid test configurations\n"
            "  false negatives  1.0% of 100 valid test configurations\n"
            "  recognition      210.5 µs mean\n"
            "  evaluations      57\n"
            "  iterations       12\n"
            "  duration         4.12 s\n"
            "  search           3.46 s\n"
            "  termination      converged\n");
}

TEST(FormatLearnSummary, MinusOneIsNotMeasuredWhateverTheTestSet) {
  v1::LearnSummary summary;
  summary.set_strategy(v1::TOPOLOGY_STRATEGY_STAR);
  summary.set_false_positive_rate(-1);
  summary.set_false_negative_rate(-1);
  summary.set_mean_recognition_us(-1);
  summary.set_test_invalid(5);
  summary.set_test_valid(5);
  const std::string text = FormatLearnSummary(summary);
  EXPECT_NE(text.find("  false positives  not measured\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  false negatives  not measured\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  recognition      not measured\n"), std::string::npos) << text;
  // No optimizer row when none was used.
  EXPECT_EQ(text.find("optimizer"), std::string::npos) << text;
  // Zero is a measurement, not "not measured".
  summary.set_false_positive_rate(0);
  EXPECT_NE(FormatLearnSummary(summary).find("  false positives  0.0% of 5 invalid test "
                                             "configurations\n"),
            std::string::npos);
}

TEST(FormatJob, SucceededJobShowsTheSummary) {
  v1::Job job;
  job.set_id("job-0000000000000001");
  job.set_state(v1::JOB_STATE_SUCCEEDED);
  job.set_model_version(4);
  job.mutable_summary()->set_strategy(v1::TOPOLOGY_STRATEGY_OPTIMIZED);
  job.mutable_summary()->set_optimizer(v1::OPTIMIZER_RECORD_HUNT);
  job.mutable_summary()->set_iterations(9);
  const std::string text = FormatJob(job);
  EXPECT_NE(text.find("summary:\n  strategy         optimized\n  optimizer        record-hunt\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  iterations       9\n"), std::string::npos) << text;
}

v1::JobProgress Progress(const std::string& stage, double fraction, int iteration) {
  v1::JobProgress progress;
  progress.set_stage(stage);
  progress.set_fraction(fraction);
  progress.set_iteration(iteration);
  return progress;
}

TEST(FormatProgress, BarPercentAndTheFiguresThatAreSet) {
  EXPECT_EQ(FormatProgress(Progress("learning", 0.35, 0)),
            "learning    [#######-------------]  35%");
  v1::JobProgress progress = Progress("evaluating", 1, 12);
  progress.set_best_cost(0.41);
  progress.set_false_positive_rate(0.02);
  progress.set_message("hill climbing");
  EXPECT_EQ(
      FormatProgress(progress),
      "evaluating  [####################] 100%  iteration 12  best cost 0.4100  false positives "
      "2.0%  hill climbing");
  EXPECT_EQ(FormatProgress({}), "waiting     [--------------------]   0%");
}

v1::JobProgress Search(double fraction, int iteration, double cost, double fp, double us) {
  v1::JobProgress progress = Progress("search", fraction, iteration);
  progress.set_best_cost(cost);
  progress.set_false_positive_rate(fp);
  progress.set_mean_recognition_us(us);
  return progress;
}

TEST(FormatProgress, SearchStageShowsTheBestTopologysFigures) {
  v1::JobProgress progress = Search(0.52, 7, 0.84, 0.06, 210.4);
  EXPECT_EQ(FormatProgress(progress),
            "search      [##########----------]  52%  iteration 7  best cost 0.840  FP 6.0%  "
            "210 µs");
  progress.set_message("31 topologies evaluated");
  EXPECT_EQ(FormatProgress(progress),
            "search      [##########----------]  52%  iteration 7  best cost 0.840  FP 6.0%  "
            "210 µs  31 topologies evaluated");
  // Zeros are results in the search: iteration 0 and a topology without
  // false positives still show.
  EXPECT_EQ(
      FormatProgress(Search(0.3, 0, 0.5, 0, 95)),
      "search      [######--------------]  30%  iteration 0  best cost 0.500  FP 0.0%  95 µs");
}

TEST(FormatProgress, SearchBeforeAnyTopologyIsEvaluatedShowsOnlyTheIteration) {
  EXPECT_EQ(FormatProgress(Search(0.3, 0, std::numeric_limits<double>::infinity(), -1, 0)),
            "search      [######--------------]  30%  iteration 0");
}

TEST(FormatProgress, OtherStagesHideUnsetAndUnmeasuredFigures) {
  v1::JobProgress progress = Progress("validation", 0.9, 0);
  progress.set_best_cost(std::numeric_limits<double>::infinity());
  progress.set_false_positive_rate(-1);
  progress.set_mean_recognition_us(-1);
  EXPECT_EQ(FormatProgress(progress), "validation  [##################--]  90%");
}

TEST(ProgressDisplay, OffATerminalASearchPrintsOnlyNewIterationsPercentsAndStages) {
  std::ostringstream out;
  ProgressDisplay display(out, /*terminal=*/false);
  display.Show(Search(0.30, 1, 0.9, 0.1, 200));
  display.Show(Search(0.30, 1, 0.8, 0.05, 190));  // a better topology, same step: nothing
  v1::JobProgress message = Search(0.30, 1, 0.8, 0.05, 190);
  message.set_message("12 topologies evaluated");
  display.Show(message);                           // only the message changed: nothing
  display.Show(Search(0.30, 2, 0.8, 0.05, 190));   // next iteration
  display.Show(Search(0.314, 2, 0.8, 0.05, 190));  // 31%
  display.Show(Search(0.312, 2, 0.7, 0.05, 190));  // still 31%: nothing
  display.Show(Progress("validation", 0.312, 2));  // next stage
  display.Close();
  EXPECT_EQ(out.str(),
            "search      [######--------------]  30%  iteration 1  best cost 0.900  FP 10.0%  "
            "200 µs\n"
            "search      [######--------------]  30%  iteration 2  best cost 0.800  FP 5.0%  "
            "190 µs\n"
            "search      [######--------------]  31%  iteration 2  best cost 0.800  FP 5.0%  "
            "190 µs\n"
            "validation  [######--------------]  31%  iteration 2\n");
}

TEST(ProgressDisplay, OnATerminalEveryChangedFigureIsRedrawn) {
  std::ostringstream out;
  ProgressDisplay display(out, /*terminal=*/true);
  display.Show(Search(0.30, 1, 0.9, 0.1, 200));
  display.Show(Search(0.30, 1, 0.8, 0.1, 200));
  display.Show(Search(0.30, 1, 0.8, 0.1, 200));
  display.Close();
  EXPECT_EQ(out.str(),
            "\rsearch      [######--------------]  30%  iteration 1  best cost 0.900  FP 10.0%  "
            "200 µs"
            "\rsearch      [######--------------]  30%  iteration 1  best cost 0.800  FP 10.0%  "
            "200 µs\n");
}

TEST(ProgressDisplay, RedrawsInPlaceOnATerminal) {
  std::ostringstream out;
  ProgressDisplay display(out, /*terminal=*/true);
  display.Show(Progress("evaluating", 0.5, 3));
  display.Show(Progress("evaluating", 0.5, 3));
  display.Show(Progress("writing", 1, 0));
  display.Close();
  // The shorter second line blanks the rest of the first: "  iteration 3".
  EXPECT_EQ(out.str(),
            "\revaluating  [##########----------]  50%  iteration 3"
            "\rwriting     [####################] 100%" +
                std::string(13, ' ') + "\n");
}

TEST(ProgressDisplay, OneLinePerChangeElsewhere) {
  std::ostringstream out;
  ProgressDisplay display(out, /*terminal=*/false);
  display.Show(Progress("loading", 0, 0));
  display.Show(Progress("loading", 0, 0));
  display.Show(Progress("learning", 0.5, 0));
  display.Close();
  EXPECT_EQ(out.str(),
            "loading     [--------------------]   0%\n"
            "learning    [##########----------]  50%\n");
}

TEST(FormatEnvironmentLine, SizeResolutionAndOrigin) {
  v1::Environment environment;
  environment.set_name("lab");
  environment.set_version(2);
  v1::OccupancyMap& map = *environment.mutable_map();
  map.set_width(500);
  map.set_height(400);
  map.set_resolution(0.01384);
  *map.mutable_origin() = Pose(-3, -2.5, 0, 0);
  EXPECT_EQ(FormatEnvironmentLine(environment),
            "lab  version 2  500 x 400 cells of 0.0138 m (6.92 x 5.54 m), origin (-3.000, "
            "-2.500)\n");
  *map.mutable_origin() = Pose(0, 0, 0, 90);
  EXPECT_NE(FormatEnvironmentLine(environment).find("yaw 90.0°"), std::string::npos);
}

TEST(FormatPredictPosesResponse, PerObjectCountMeanAndSpread) {
  v1::PredictPosesResponse response;
  EXPECT_EQ(FormatPredictPosesResponse(response),
            "nothing to predict: no recognized scene misses an object\n");
  auto* instance = response.add_instances();
  instance->set_category("gedeck");
  instance->set_model_version(3);
  instance->set_confidence(0.625);
  *instance->add_missing_objects() = Ref("Cup", "1");
  for (double x : {1.0, 1.2}) {
    auto* pose = response.add_poses();
    *pose->mutable_object() = Ref("Cup", "1");
    *pose->mutable_pose() = Pose(x, 2.0, 0.75, 0);
    pose->set_category("gedeck");
  }
  const std::string text = FormatPredictPosesResponse(response);
  EXPECT_NE(text.find("[0] gedeck v3  confidence 0.625  1 object missing"), std::string::npos)
      << text;
  EXPECT_NE(text.find("Cup#1   2      (1.100, 2.000, 0.750)  0.100 m  gedeck"), std::string::npos)
      << text;
}

TEST(FormatNextBestViewResponse, TheViewWithEveryCostOrWhyNone) {
  v1::NextBestViewResponse response;
  response.set_reason("no view is worth it: best utility 0.05 < min_utility 0.1");
  response.set_active_poses(12);
  response.set_candidates(400);
  EXPECT_EQ(FormatNextBestViewResponse(response),
            "no view: no view is worth it: best utility 0.05 < min_utility 0.1\n"
            "  12 predicted poses still active, 400 views rated\n");
  response.set_found(true);
  v1::View& view = *response.mutable_view();
  view.mutable_robot()->set_x(-0.831);
  view.mutable_robot()->set_y(-0.185);
  view.mutable_robot()->set_yaw_deg(108);
  view.mutable_robot()->set_pan_deg(20);
  view.mutable_robot()->set_tilt_deg(-39.6);
  *view.mutable_camera_pose() = Pose(-0.831, -0.185, 1.486, 128);
  view.add_object_types("Cup");
  view.add_object_types("PlateDeep");
  response.mutable_rating()->set_rating(0.9369);
  response.mutable_rating()->set_utility(323.295);
  response.mutable_rating()->set_travel_distance(0.31);
  response.set_covered_poses(666);
  response.set_active_poses(1000);
  response.set_iterations(2);
  const std::string text = FormatNextBestViewResponse(response);
  EXPECT_TRUE(
      text.starts_with("drive to   x -0.831  y -0.185  yaw 108.0°  (0.31 m)\n"
                       "point      pan 20.0°  tilt -39.6°\n"))
      << text;
  EXPECT_NE(text.find("search     Cup, PlateDeep\n"), std::string::npos) << text;
  EXPECT_NE(text.find("covers     666 of 1000 active predicted poses\n"), std::string::npos);
  EXPECT_NE(text.find("rating     0.9369  utility 323.295"), std::string::npos) << text;
  EXPECT_NE(text.find("planning   2 iterations, 400 views rated\n"), std::string::npos) << text;
}

}  // namespace
}  // namespace sightline::cli
