#include "formats/demonstration_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "tests/formats/test_util.h"

namespace sightline::formats {
namespace {

using test_util::FormatErrorOf;
using test_util::Observation;
using test_util::SameMessage;
using test_util::SameUploads;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string ParseError(std::string_view text) {
  return FormatErrorOf([&] { ParseDemonstrationJson(text); });
}

// One valid scene with `object` as the only object, for error tests.
std::string SceneWithObject(std::string_view object) {
  return R"({"scenes":[{"category":"c","snapshots":[{"objects":[)" + std::string(object) + "]}]}]}";
}

constexpr std::string_view kCup =
    R"({"type":"Cup","id":"1","position":[1,2,3],"orientation":[1,0,0,0]})";

std::vector<DemonstrationUpload> SampleUploads() {
  std::vector<DemonstrationUpload> uploads(2);
  uploads[0].header.set_category("breakfast_setting");
  uploads[0].header.set_source("unit test \"quoted\" \u00e4");
  uploads[0].header.set_idempotency_key("key-1");
  v1::ObjectType& cup = *uploads[0].header.add_object_types();
  cup.set_type("Cup");
  cup.set_symmetry(v1::SYMMETRY_AXIAL);
  cup.mutable_axis()->set_y(1.0);
  v1::ObjectType& ball = *uploads[0].header.add_object_types();
  ball.set_type("Ball");
  ball.set_symmetry(v1::SYMMETRY_SPHERICAL);
  v1::ObjectType& unspecified = *uploads[0].header.add_object_types();
  unspecified.set_type("Box");
  // Values that only survive with shortest-round-trip or full precision.
  *uploads[0].snapshots.emplace_back().add_objects() =
      Observation("Cup", "011021054100", 0.1 + 0.2, 1.0 / 3.0, -1e-300, 0.7071067811865476,
                  std::nextafter(0.0, 1.0), -0.0, 0.7071067811865475, 0.93);
  *uploads[0].snapshots.back().add_objects() =
      Observation("PlateDeep", "", 1e300, std::nextafter(1.0, 2.0), 2.0, 1, 0, 0, 0);
  uploads[0].snapshots.emplace_back();  // an empty snapshot is the server's to judge
  uploads[1].header.set_category("other");
  *uploads[1].snapshots.emplace_back().add_objects() =
      Observation("marker_0", "7", -1.5, 0, 0, 0, 0, 0, 1, 1.0);
  return uploads;
}

TEST(DemonstrationJson, WriteThenParseIsExact) {
  const std::vector<DemonstrationUpload> uploads = SampleUploads();
  const std::string text = WriteDemonstrationJson(uploads);
  const std::vector<DemonstrationUpload> parsed = ParseDemonstrationJson(text);
  EXPECT_TRUE(SameUploads(uploads, parsed)) << text;
  // MessageDifferencer compares doubles with ==; check the bits too.
  const v1::ObjectObservation& before = uploads[0].snapshots[0].objects(0);
  const v1::ObjectObservation& after = parsed[0].snapshots[0].objects(0);
  EXPECT_EQ(std::signbit(after.pose().orientation().y()), true);
  EXPECT_EQ(after.pose().position().x(), before.pose().position().x());
  EXPECT_EQ(after.pose().orientation().x(), std::nextafter(0.0, 1.0));
  EXPECT_EQ(WriteDemonstrationJson(parsed), text);
}

TEST(DemonstrationJson, WritesOneObjectPerLine) {
  const std::string text = WriteDemonstrationJson(SampleUploads());
  EXPECT_THAT(text, StartsWith(R"({"quaternion_order":"wxyz","scenes":[)"));
  EXPECT_THAT(text, HasSubstr("\n   {\"type\":\"PlateDeep\",\"id\":\"\",\"position\":"));
  EXPECT_EQ(text.back(), '\n');
}

TEST(DemonstrationJson, WriteRejectsNonFiniteNumbersWithPath) {
  std::vector<DemonstrationUpload> uploads = SampleUploads();
  uploads[1].snapshots[0].mutable_objects(0)->mutable_pose()->mutable_orientation()->set_z(
      std::numeric_limits<double>::quiet_NaN());
  EXPECT_THAT(FormatErrorOf([&] { WriteDemonstrationJson(uploads); }),
              StartsWith("scenes[1].snapshots[0].objects[0].orientation: "));
}

TEST(DemonstrationJson, WriteEmptyListParsesBack) {
  EXPECT_TRUE(ParseDemonstrationJson(WriteDemonstrationJson({})).empty());
}

TEST(DemonstrationJson, ParsesSingleSceneForm) {
  const auto uploads = ParseDemonstrationJson(
      R"({"category":"breakfast_setting","source":"hand","snapshots":[{"objects":[)" +
      std::string(kCup) + "]},{\"objects\":[]}]}");
  ASSERT_EQ(uploads.size(), 1u);
  EXPECT_EQ(uploads[0].header.category(), "breakfast_setting");
  EXPECT_EQ(uploads[0].header.source(), "hand");
  ASSERT_EQ(uploads[0].snapshots.size(), 2u);
  EXPECT_TRUE(SameMessage(Observation("Cup", "1", 1, 2, 3, 1, 0, 0, 0),
                          uploads[0].snapshots[0].objects(0)));
  EXPECT_EQ(uploads[0].snapshots[1].objects_size(), 0);
}

TEST(DemonstrationJson, FileSourceIsTheDefaultForScenes) {
  const auto uploads = ParseDemonstrationJson(R"({"source":"file","scenes":[
      {"category":"a","snapshots":[]},
      {"category":"b","source":"own","snapshots":[]}]})");
  ASSERT_EQ(uploads.size(), 2u);
  EXPECT_EQ(uploads[0].header.source(), "file");
  EXPECT_EQ(uploads[1].header.source(), "own");
}

TEST(DemonstrationJson, IgnoresUnknownKeys) {
  const auto uploads = ParseDemonstrationJson(
      R"({"format":"x","frame":"/map","quaternion_order":"wxyz","confidence_note":"n",
          "scenes":[{"category":"a","extra":{"deep":[1]},"snapshots":[{"set_id":4,"objects":[
          {"type":"Cup","id":"1","position":[1,2,3],"orientation":[1,0,0,0],"frame":"f"}]}]}]})");
  ASSERT_EQ(uploads.size(), 1u);
  EXPECT_EQ(uploads[0].snapshots[0].objects(0).type(), "Cup");
}

TEST(DemonstrationJson, IntegerIdsBecomeDecimalStrings) {
  const auto uploads = ParseDemonstrationJson(R"({"category":"a","snapshots":[{"objects":[
      {"type":"A","id":7,"position":[0,0,0],"orientation":[1,0,0,0]},
      {"type":"B","id":-3,"position":[0,0,0],"orientation":[1,0,0,0]},
      {"type":"C","id":18446744073709551615,"position":[0,0,0],"orientation":[1,0,0,0]},
      {"type":"D","id":"007","position":[0,0,0],"orientation":[1,0,0,0]}]}]})");
  const v1::Snapshot& snapshot = uploads.at(0).snapshots.at(0);
  EXPECT_EQ(snapshot.objects(0).id(), "7");
  EXPECT_EQ(snapshot.objects(1).id(), "-3");
  EXPECT_EQ(snapshot.objects(2).id(), "18446744073709551615");
  EXPECT_EQ(snapshot.objects(3).id(), "007");
}

TEST(DemonstrationJson, ConfidenceIsOptional) {
  const auto uploads = ParseDemonstrationJson(SceneWithObject(
      R"({"type":"A","id":"1","position":[0,0,0],"orientation":[1,0,0,0],"confidence":0.25},)" +
      std::string(kCup)));
  const v1::Snapshot& snapshot = uploads.at(0).snapshots.at(0);
  EXPECT_EQ(snapshot.objects(0).confidence(), 0.25);
  EXPECT_EQ(snapshot.objects(1).confidence(), 0.0);
}

TEST(DemonstrationJson, DoesNotJudgeValues) {
  // Zero quaternions and huge values are for the server's validation to reject.
  const auto uploads = ParseDemonstrationJson(SceneWithObject(
      R"({"type":"","id":"","position":[1e308,0,0],"orientation":[0,0,0,0],"confidence":7})"));
  EXPECT_EQ(uploads.at(0).snapshots.at(0).objects(0).pose().orientation().w(), 0.0);
}

TEST(DemonstrationJson, ObjectTypesFromFileAndScene) {
  const auto uploads = ParseDemonstrationJson(R"({
      "object_types":[{"type":"Cup","symmetry":"axial"},{"type":"Plate","symmetry":"none"}],
      "scenes":[
        {"category":"a","snapshots":[]},
        {"category":"b","snapshots":[],"object_types":[
           {"type":"Plate","symmetry":"axial","axis":[0,0,1]},{"type":"Ball","symmetry":"spherical"},
           {"type":"Box"}]}]})");
  ASSERT_EQ(uploads.size(), 2u);
  const auto& a = uploads[0].header.object_types();
  ASSERT_EQ(a.size(), 2);
  EXPECT_EQ(a[0].type(), "Cup");
  EXPECT_EQ(a[0].symmetry(), v1::SYMMETRY_AXIAL);
  EXPECT_FALSE(a[0].has_axis());  // unset means local Y; the server applies that default
  EXPECT_EQ(a[1].symmetry(), v1::SYMMETRY_NONE);

  const auto& b = uploads[1].header.object_types();
  ASSERT_EQ(b.size(), 4);
  EXPECT_EQ(b[0].type(), "Cup");
  EXPECT_EQ(b[1].type(), "Plate");  // overridden in place
  EXPECT_EQ(b[1].symmetry(), v1::SYMMETRY_AXIAL);
  ASSERT_TRUE(b[1].has_axis());
  EXPECT_EQ(b[1].axis().z(), 1.0);
  EXPECT_EQ(b[2].symmetry(), v1::SYMMETRY_SPHERICAL);
  EXPECT_EQ(b[3].type(), "Box");
  EXPECT_EQ(b[3].symmetry(), v1::SYMMETRY_UNSPECIFIED);
}

TEST(DemonstrationJsonErrors, MissingCategory) {
  EXPECT_EQ(ParseError(R"({"scenes":[{"snapshots":[]}]})"),
            "scenes[0].category: missing required field");
  EXPECT_EQ(ParseError(R"({"snapshots":[]})"), "category: missing required field");
}

TEST(DemonstrationJsonErrors, OrientationWithThreeNumbers) {
  EXPECT_EQ(ParseError(R"({"scenes":[{"category":"c","snapshots":[{"objects":[]},{"objects":[)" +
                       std::string(kCup) +
                       R"(,{"type":"A","id":"1","position":[0,0,0],"orientation":[1,0,0]}]}]}]})"),
            "scenes[0].snapshots[1].objects[1].orientation: expected an array of 4 numbers, got an "
            "array of 3 elements");
}

TEST(DemonstrationJsonErrors, PositionNotAnArray) {
  EXPECT_EQ(ParseError(SceneWithObject(
                R"({"type":"A","id":"1","position":{"x":0},"orientation":[1,0,0,0]})")),
            "scenes[0].snapshots[0].objects[0].position: expected an array of 3 numbers, got an "
            "object");
  EXPECT_EQ(ParseError(SceneWithObject(
                R"({"type":"A","id":"1","position":[0,"1",0],"orientation":[1,0,0,0]})")),
            "scenes[0].snapshots[0].objects[0].position: expected an array of 3 numbers, got a "
            "string at [1]");
}

TEST(DemonstrationJsonErrors, TypeNotAString) {
  EXPECT_EQ(ParseError(SceneWithObject(
                R"({"type":3,"id":"1","position":[0,0,0],"orientation":[1,0,0,0]})")),
            "scenes[0].snapshots[0].objects[0].type: expected a string, got a number");
}

TEST(DemonstrationJsonErrors, TruncatedJson) {
  const std::string text = SceneWithObject(kCup);
  EXPECT_THAT(ParseError(std::string_view(text).substr(0, text.size() / 2)),
              StartsWith("$: invalid JSON: "));
  EXPECT_THAT(ParseError(""), StartsWith("$: invalid JSON: "));
}

TEST(DemonstrationJsonErrors, NanLiteralIsNotJson) {
  EXPECT_THAT(ParseError(SceneWithObject(
                  R"({"type":"A","id":"1","position":[NaN,0,0],"orientation":[1,0,0,0]})")),
              StartsWith("$: invalid JSON: "));
}

// nlohmann reports a number beyond double's range as out_of_range, not as a
// parse error; it must still be a FormatError (found by fuzz_demonstration_json).
TEST(DemonstrationJsonErrors, NumberBeyondDoubleIsAFormatError) {
  EXPECT_THAT(ParseError(SceneWithObject(
                  R"({"type":"A","id":"1","position":[1e400,0,0],"orientation":[1,0,0,0]})")),
              StartsWith("$: invalid JSON: number overflow"));
}

TEST(DemonstrationJsonErrors, WrongQuaternionOrder) {
  EXPECT_EQ(ParseError(R"({"quaternion_order":"xyzw","scenes":[]})"),
            "quaternion_order: only \"wxyz\" is supported, got \"xyzw\"");
  EXPECT_EQ(ParseError(R"({"scenes":[{"category":"c","quaternion_order":"xyzw","snapshots":[]}]})"),
            "scenes[0].quaternion_order: only \"wxyz\" is supported, got \"xyzw\"");
}

TEST(DemonstrationJsonErrors, StructuralMistakes) {
  EXPECT_EQ(ParseError("[]"), "$: expected an object, got an array of 0 elements");
  EXPECT_EQ(ParseError(R"({"scenes":{}})"), "scenes: expected an array, got an object");
  EXPECT_EQ(ParseError(R"({"scenes":[{"category":"c"}]})"),
            "scenes[0].snapshots: missing required field");
  EXPECT_EQ(ParseError(R"({"scenes":[{"category":"c","snapshots":[{}]}]})"),
            "scenes[0].snapshots[0].objects: missing required field");
  EXPECT_EQ(ParseError(R"({"category":"c","scenes":[]})"),
            "$: has both \"scenes\" and \"category\"; use either the multi-scene or the "
            "single-scene form");
  EXPECT_EQ(ParseError(SceneWithObject(
                R"({"type":"A","id":1.5,"position":[0,0,0],"orientation":[1,0,0,0]})")),
            "scenes[0].snapshots[0].objects[0].id: expected a string or an integer");
  EXPECT_EQ(
      ParseError(SceneWithObject(
          R"({"type":"A","id":"1","position":[0,0,0],"orientation":[1,0,0,0],"confidence":null})")),
      "scenes[0].snapshots[0].objects[0].confidence: expected a number, got null");
  EXPECT_EQ(ParseError(SceneWithObject(R"({"id":"1","position":[0,0,0],"orientation":[1,0,0,0]})")),
            "scenes[0].snapshots[0].objects[0].type: missing required field");
}

TEST(DemonstrationJsonErrors, BadObjectTypes) {
  EXPECT_EQ(
      ParseError(R"({"object_types":[{"type":"Cup","symmetry":"round"}],"scenes":[]})"),
      "object_types[0].symmetry: expected \"none\", \"axial\" or \"spherical\", got \"round\"");
  EXPECT_EQ(
      ParseError(
          R"({"category":"c","snapshots":[],"object_types":[{"type":"Cup"},{"type":"Cup"}]})"),
      "object_types[1].type: duplicate object type \"Cup\"");
  EXPECT_EQ(
      ParseError(R"({"category":"c","snapshots":[],"object_types":[{"type":"Cup","axis":[0,1]}]})"),
      "object_types[0].axis: expected an array of 3 numbers, got an array of 2 elements");
}

TEST(ObjectsJson, ParsesObjects) {
  const auto objects = ParseObjectsJson(
      R"({"objects":[)" + std::string(kCup) +
      R"(,{"type":"B","id":2,"position":[4,5,6],"orientation":[0,1,0,0],"confidence":0.5}]})");
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_TRUE(SameMessage(Observation("Cup", "1", 1, 2, 3, 1, 0, 0, 0), objects[0]));
  EXPECT_TRUE(SameMessage(Observation("B", "2", 4, 5, 6, 0, 1, 0, 0, 0.5), objects[1]));
  EXPECT_TRUE(ParseObjectsJson(R"({"objects":[]})").empty());
}

TEST(ObjectsJson, ErrorsNameThePath) {
  EXPECT_EQ(FormatErrorOf([] {
              ParseObjectsJson(R"({"objects":[{"type":"A","id":"1","position":[0,0,0]}]})");
            }),
            "objects[0].orientation: missing required field");
  EXPECT_EQ(FormatErrorOf([] { ParseObjectsJson(R"({})"); }), "objects: missing required field");
  EXPECT_THAT(FormatErrorOf([] { ParseObjectsJson(R"({"objects":[)"); }),
              StartsWith("$: invalid JSON: "));
}

}  // namespace
}  // namespace sightline::formats
