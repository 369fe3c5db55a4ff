#pragma once
// Helpers shared by the formats tests.

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "formats/demonstration_file.h"
#include "sightline/v1/types.pb.h"

namespace sightline::formats::test_util {

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot open " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline v1::ObjectObservation Observation(std::string type, std::string id, double px, double py,
                                         double pz, double qw, double qx, double qy, double qz,
                                         double confidence = 0.0) {
  v1::ObjectObservation object;
  object.set_type(std::move(type));
  object.set_id(std::move(id));
  v1::Pose& pose = *object.mutable_pose();
  pose.mutable_position()->set_x(px);
  pose.mutable_position()->set_y(py);
  pose.mutable_position()->set_z(pz);
  pose.mutable_orientation()->set_w(qw);
  pose.mutable_orientation()->set_x(qx);
  pose.mutable_orientation()->set_y(qy);
  pose.mutable_orientation()->set_z(qz);
  object.set_confidence(confidence);
  return object;
}

inline ::testing::AssertionResult SameMessage(const google::protobuf::Message& expected,
                                              const google::protobuf::Message& actual) {
  std::string difference;
  google::protobuf::util::MessageDifferencer differencer;
  differencer.ReportDifferencesToString(&difference);
  if (differencer.Compare(expected, actual)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << difference;
}

inline ::testing::AssertionResult SameUploads(const std::vector<DemonstrationUpload>& expected,
                                              const std::vector<DemonstrationUpload>& actual) {
  if (expected.size() != actual.size()) {
    return ::testing::AssertionFailure()
           << expected.size() << " scenes expected, got " << actual.size();
  }
  for (std::size_t s = 0; s < expected.size(); ++s) {
    if (auto same = SameMessage(expected[s].header, actual[s].header); !same) {
      return same << " (scene " << s << " header)";
    }
    if (expected[s].snapshots.size() != actual[s].snapshots.size()) {
      return ::testing::AssertionFailure()
             << "scene " << s << ": " << expected[s].snapshots.size() << " snapshots expected, got "
             << actual[s].snapshots.size();
    }
    for (std::size_t n = 0; n < expected[s].snapshots.size(); ++n) {
      if (auto same = SameMessage(expected[s].snapshots[n], actual[s].snapshots[n]); !same) {
        return same << " (scene " << s << " snapshot " << n << ")";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

// Runs `parse` and returns the FormatError message, or a marker if none was thrown.
template <typename Parse>
std::string FormatErrorOf(Parse&& parse) {
  try {
    parse();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "<no FormatError>";
}

}  // namespace sightline::formats::test_util
