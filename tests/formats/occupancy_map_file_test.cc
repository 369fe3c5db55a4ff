#include "formats/occupancy_map_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/formats/test_util.h"
#include "tests/support/real_data.h"

namespace sightline::formats {
namespace {

using test_util::FormatErrorOf;

TEST(OccupancyMapJson, ParsesRunLengthsAndPlainData) {
  const v1::OccupancyMap rle = ParseOccupancyMapJson(
      R"({"width":3,"height":2,"resolution":0.05,"origin":[-1.5,2.0,0.5],"frame":"/map",
          "data_rle":[[-1,2],[0,3],[100,1]]})");
  EXPECT_EQ(rle.width(), 3);
  EXPECT_EQ(rle.height(), 2);
  EXPECT_EQ(rle.resolution(), 0.05);
  EXPECT_EQ(rle.origin().position().x(), -1.5);
  EXPECT_EQ(rle.origin().position().y(), 2.0);
  EXPECT_NEAR(rle.origin().orientation().w(), std::cos(0.25), 1e-15);
  EXPECT_NEAR(rle.origin().orientation().z(), std::sin(0.25), 1e-15);
  EXPECT_EQ(rle.cells(), std::string("\xff\xff\x00\x00\x00\x64", 6));
  const v1::OccupancyMap plain = ParseOccupancyMapJson(
      R"({"width":3,"height":2,"resolution":0.05,"origin":[-1.5,2.0,0.5],
          "data":[-1,-1,0,0,0,100]})");
  EXPECT_EQ(plain.cells(), rle.cells());
}

TEST(OccupancyMapJson, RoundTrips) {
  const std::string text =
      R"({"width":4,"height":3,"resolution":0.1,"origin":[1.0,-2.0,-0.3],
          "data":[0,0,0,40,41,100,100,-1,-1,7,0,0]})";
  const v1::OccupancyMap map = ParseOccupancyMapJson(text);
  const std::string written = OccupancyMapJson(map);
  EXPECT_NE(written.find("data_rle"), std::string::npos);
  const v1::OccupancyMap again = ParseOccupancyMapJson(written);
  EXPECT_EQ(again.width(), map.width());
  EXPECT_EQ(again.height(), map.height());
  EXPECT_EQ(again.resolution(), map.resolution());
  EXPECT_EQ(again.cells(), map.cells());
  EXPECT_EQ(again.origin().position().x(), 1.0);
  EXPECT_NEAR(again.origin().orientation().z(), map.origin().orientation().z(), 1e-15);
  EXPECT_NEAR(again.origin().orientation().w(), map.origin().orientation().w(), 1e-15);
}

TEST(OccupancyMapJson, ErrorsNameThePath) {
  const auto error = [](const std::string& body) {
    return FormatErrorOf([&] { ParseOccupancyMapJson(body); });
  };
  EXPECT_EQ(error(R"({"height":1,"resolution":1,"origin":[0,0,0],"data":[0]})"),
            "width: missing required field");
  EXPECT_EQ(error(R"({"width":0,"height":1,"resolution":1,"origin":[0,0,0],"data":[]})"),
            "width: expected an integer in 1..10000, got 0");
  EXPECT_EQ(error(R"({"width":1.5,"height":1,"resolution":1,"origin":[0,0,0],"data":[0]})"),
            "width: expected an integer, got 1.5");
  EXPECT_EQ(error(R"({"width":10000,"height":10000,"resolution":1,"origin":[0,0,0],"data":[]})"),
            "height: width * height = 100000000 exceeds 25000000 cells");
  EXPECT_EQ(error(R"({"width":1,"height":1,"resolution":0,"origin":[0,0,0],"data":[0]})"),
            "resolution: expected a resolution in (0, 10] metres, got 0");
  EXPECT_EQ(error(R"({"width":1,"height":1,"resolution":11,"origin":[0,0,0],"data":[0]})"),
            "resolution: expected a resolution in (0, 10] metres, got 11");
  EXPECT_EQ(error(R"({"width":1,"height":1,"resolution":1,"origin":[0,0],"data":[0]})"),
            "origin: expected an array of 3 numbers, got an array of 2 elements");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0]})"),
            "$: expected the cells as data_rle or data");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data":[0]})"),
            "data: expected width * height = 2 values, got 1");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data":[0,101]})"),
            "data[1]: expected an integer in -1..100, got 101");
  // 2^64 - 1 is not -1 (unknown), however an integer parser wraps it.
  EXPECT_EQ(error(R"({"width":1,"height":1,"resolution":1,"origin":[0,0,0],)"
                  R"("data":[18446744073709551615]})"),
            "data[0]: expected an integer in -1..100, got 18446744073709551615");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data":[0,"x"]})"),
            "data[1]: expected a number, got a string");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data_rle":[[0,1]]})"),
            "data_rle: the runs cover 1 cells, expected width * height = 2");
  EXPECT_EQ(
      error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data_rle":[[0,1],[-2,1]]})"),
      "data_rle[1][0]: expected an integer in -1..100, got -2");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data_rle":[[0,3]]})"),
            "data_rle[0][1]: the runs exceed width * height = 2 cells");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data_rle":[[0]]})"),
            "data_rle[0]: expected [value, count]");
  EXPECT_EQ(error(R"({"width":2,"height":1,"resolution":1,"origin":[0,0,0],"data_rle":[[0,-1]]})"),
            "data_rle[0][1]: expected an integer in 0..25000000, got -1");
  EXPECT_EQ(error(R"([1])"), "$: expected an object");
}

TEST(OccupancyMapJson, ReadsTheLabMap) {
  SIGHTLINE_REQUIRE_REAL_DATA(data_dir);
  const v1::OccupancyMap map =
      ParseOccupancyMapJson(test_util::ReadFile(data_dir / "env/lab_map.json"));
  EXPECT_EQ(map.width(), 500);
  EXPECT_EQ(map.height(), 500);
  EXPECT_EQ(map.resolution(), 0.01384);
  EXPECT_EQ(map.origin().position().x(), -3.0);
  // The file's own cell counts.
  long long free = 0, occupied = 0, unknown = 0;
  for (char c : map.cells()) {
    const auto v = static_cast<unsigned char>(c);
    free += v == 0;
    occupied += v == 100;
    unknown += v == 255;
  }
  EXPECT_EQ(free, 87865);
  EXPECT_EQ(occupied, 3485);
  EXPECT_EQ(unknown, 158650);
  EXPECT_EQ(ParseOccupancyMapJson(OccupancyMapJson(map)).cells(), map.cells());
}

}  // namespace
}  // namespace sightline::formats
