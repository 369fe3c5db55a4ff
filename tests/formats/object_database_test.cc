#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "formats/demonstration_file.h"
#include "tests/formats/test_util.h"

namespace sightline::formats {
namespace {

using test_util::FormatErrorOf;

TEST(ObjectDatabaseJson, OneEntryPerTypeSortedAxialWins) {
  const auto types = ParseObjectDatabaseJson(R"({"source":"x","objects":{
      "textured/Smacks":{"type":"Smacks","rotation_invariant":false,"normals":{}},
      "segmentable/Cup":{"type":"Cup","rotation_invariant":true},
      "descriptor/Smacks":{"type":"Smacks","rotation_invariant":true},
      "marker/marker_1":{"type":"marker_1","rotation_invariant":false}}})");
  ASSERT_EQ(types.size(), 3u);
  EXPECT_EQ(types[0].type(), "Cup");
  EXPECT_EQ(types[0].symmetry(), v1::SYMMETRY_AXIAL);
  ASSERT_TRUE(types[0].has_axis());
  EXPECT_EQ(types[0].axis().x(), 0.0);
  EXPECT_EQ(types[0].axis().y(), 1.0);
  EXPECT_EQ(types[0].axis().z(), 0.0);
  EXPECT_EQ(types[1].type(), "Smacks");
  EXPECT_EQ(types[1].symmetry(), v1::SYMMETRY_AXIAL);
  EXPECT_EQ(types[2].type(), "marker_1");
  EXPECT_EQ(types[2].symmetry(), v1::SYMMETRY_NONE);
  EXPECT_FALSE(types[2].has_axis());
}

TEST(ObjectDatabaseJson, NormalsFromTheTypesOwnFile) {
  const auto types = ParseObjectDatabaseJson(R"({"objects":{
      "segmentable/Cup":{"type":"Cup","rotation_invariant":true,"normals":{
          "Cup_gedeck_schrank_2.nv.txt":[[1,0,0]],
          "Cup.nv.txt":[[0,0,-1],[0,0.5,-0.866]]}},
      "descriptor/Smacks":{"type":"Smacks","rotation_invariant":false,"normals":{}},
      "textured/Smacks":{"type":"Smacks","rotation_invariant":false,
          "normals":{"Smacks_variant.nv.txt":[[0,1,0]]}},
      "marker/marker_1":{"type":"marker_1","rotation_invariant":false}}})");
  ASSERT_EQ(types.size(), 3u);
  ASSERT_EQ(types[0].normals_size(), 2);
  EXPECT_EQ(types[0].normals(0).z(), -1.0);
  EXPECT_EQ(types[0].normals(1).y(), 0.5);
  EXPECT_EQ(types[0].normals(1).z(), -0.866);
  // Without a file named after the type, the (first) other one.
  ASSERT_EQ(types[1].normals_size(), 1);
  EXPECT_EQ(types[1].normals(0).y(), 1.0);
  EXPECT_EQ(types[2].normals_size(), 0);  // visible from anywhere

  EXPECT_EQ(
      FormatErrorOf([] {
        ParseObjectDatabaseJson(
            R"({"objects":{"m/A":{"type":"A","rotation_invariant":true,"normals":{"A.nv.txt":[[1,0]]}}}})");
      }),
      "objects.m/A.normals.A.nv.txt[0]: expected an array of 3 numbers, got an array of 2 "
      "elements");
  EXPECT_EQ(FormatErrorOf([] {
              ParseObjectDatabaseJson(
                  R"({"objects":{"m/A":{"type":"A","rotation_invariant":true,"normals":[]}}})");
            }),
            "objects.m/A.normals: expected an object keyed by normals file");
}

TEST(ObjectDatabaseJson, ErrorsNameThePath) {
  EXPECT_EQ(FormatErrorOf([] {
              ParseObjectDatabaseJson(R"({"objects":{"m/A":{"type":"A","rotation_invariant":1}}})");
            }),
            "objects.m/A.rotation_invariant: expected a boolean, got a number");
  EXPECT_EQ(FormatErrorOf([] {
              ParseObjectDatabaseJson(R"({"objects":{"m/A":{"rotation_invariant":true}}})");
            }),
            "objects.m/A.type: missing required field");
  EXPECT_EQ(FormatErrorOf([] { ParseObjectDatabaseJson(R"({"objects":[]})"); }),
            "objects: expected an object keyed by recognizer/type");
}

}  // namespace
}  // namespace sightline::formats
