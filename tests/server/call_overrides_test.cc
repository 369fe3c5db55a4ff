// Where a call's recognition tolerances come from: the request, then the
// caller's token, then the model, then core's default, field by field.

#include <gtest/gtest.h>

#include "convert/proto_conversion.h"
#include "convert/request_conversion.h"
#include "server/recognize_categories.h"

namespace sightline::server {
namespace {

// What a model learned with `declared` recognizes with, for a call by
// `caller` declaring `request`.
core::RecognitionParameters Resolved(const v1::RecognitionParameters& declared,
                                     const Caller& caller,
                                     const v1::RecognitionParameters& request) {
  return convert::WithOverrides(convert::ToCore(declared), CallOverrides(caller, request));
}

TEST(CallOverrides, EachNoiseFieldComesFromTheFirstSourceDeclaringIt) {
  const core::DetectorNoise defaults;
  v1::RecognitionParameters model;
  Caller caller;
  v1::RecognitionParameters request;
  core::RecognitionParameters got = Resolved(model, caller, request);
  EXPECT_EQ(got.detector_noise.position_m, defaults.position_m);
  EXPECT_EQ(got.detector_noise.angle_deg, defaults.angle_deg);

  model.mutable_detector_noise()->set_position_m(0.05);
  model.mutable_detector_noise()->set_angle_deg(8);
  got = Resolved(model, caller, request);
  EXPECT_EQ(got.detector_noise.position_m, 0.05);
  EXPECT_EQ(got.detector_noise.angle_deg, 8);

  caller.detector_noise.set_position_m(0.03);
  got = Resolved(model, caller, request);
  EXPECT_EQ(got.detector_noise.position_m, 0.03);
  EXPECT_EQ(got.detector_noise.angle_deg, 8);  // the token leaves it to the model

  request.mutable_detector_noise()->set_position_m(0);  // an exact detector, not "unset"
  request.mutable_detector_noise()->set_angle_deg(2);
  got = Resolved(model, caller, request);
  EXPECT_EQ(got.detector_noise.position_m, 0);
  EXPECT_EQ(got.detector_noise.angle_deg, 2);
}

TEST(CallOverrides, FixedTolerancesOfAModelStayUnlessTheRequestFixesOthers) {
  v1::RecognitionParameters model;  // learned before tolerances were derived
  model.set_bin_size(0.1);
  model.set_max_angle_deg(30);
  Caller caller;
  caller.detector_noise.set_angle_deg(6);
  v1::RecognitionParameters request;
  core::RecognitionParameters got = Resolved(model, caller, request);
  EXPECT_EQ(got.bin_size, 0.1);
  EXPECT_EQ(got.max_angle_deg, 30);
  EXPECT_EQ(got.detector_noise.angle_deg, 6);

  request.set_bin_size(0.2);
  got = Resolved(model, caller, request);
  EXPECT_EQ(got.bin_size, 0.2);
  EXPECT_EQ(got.max_angle_deg, 30);
}

TEST(CallOverrides, AModelStoresBothNoiseFieldsAndReadsThemBack) {
  core::RecognitionParameters learned;
  learned.detector_noise.position_m = 0.01;
  const v1::RecognitionParameters stored = convert::ToProto(learned);
  EXPECT_TRUE(stored.detector_noise().has_position_m());
  EXPECT_TRUE(stored.detector_noise().has_angle_deg());
  const core::RecognitionParameters read = convert::ToCore(stored);
  EXPECT_EQ(read.detector_noise.position_m, 0.01);
  EXPECT_EQ(read.detector_noise.angle_deg, learned.detector_noise.angle_deg);
  EXPECT_EQ(read.bin_size, learned.bin_size);
}

}  // namespace
}  // namespace sightline::server
