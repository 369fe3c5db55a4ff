// requests/json_writer.h against protobuf's own printer: wherever the
// writer writes a message, it writes what MessageToJsonString writes with
// always_print_primitive_fields, byte for byte, on random messages of every
// response (and request) type of the API.
#include "requests/json_writer.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>

#include "sightline/v1/admin.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/search.pb.h"
#include "tests/requests/random_message.h"

namespace sightline::requests {
namespace {

namespace pb = google::protobuf;

std::string Protobufs(const pb::Message& message) {
  pb::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string json;
  EXPECT_TRUE(pb::util::MessageToJsonString(message, &json, options).ok());
  return json;
}

TEST(JsonWriter, WritesRandomMessagesOfEveryTypeAsProtobufDoes) {
  std::vector<const pb::Descriptor*> types = MethodTypes(false);
  for (const pb::Descriptor* type : MethodTypes(true))
    if (std::find(types.begin(), types.end(), type) == types.end()) types.push_back(type);
  ASSERT_NE(std::find(types.begin(), types.end(), v1::ListTokensResponse::descriptor()),
            types.end());
  ASSERT_NE(std::find(types.begin(), types.end(), v1::Job::descriptor()), types.end());
  RandomFill random(40);
  int written = 0;
  int total = 0;
  int hot_written = 0;
  int hot_total = 0;
  for (const pb::Descriptor* type : types) {
    const bool hot = type == v1::RecognizeResponse::descriptor() ||
                     type == v1::PredictPosesResponse::descriptor() ||
                     type == v1::NextBestViewResponse::descriptor();
    for (int i = 0; i < 80; ++i) {
      std::unique_ptr<pb::Message> message(
          pb::MessageFactory::generated_factory()->GetPrototype(type)->New());
      random.Fill(*message, i % 5);
      std::string json;
      ++total;
      hot_total += hot;
      if (!WriteJson(*message, json)) continue;
      ++written;
      hot_written += hot;
      ASSERT_EQ(json, Protobufs(*message)) << type->full_name();
    }
  }
  // The answers that matter are written without protobuf's printer, but for
  // the strings of the generator it leaves to it.
  EXPECT_GT(written, total / 3) << written << " of " << total;
  EXPECT_GT(hot_written, hot_total / 4) << hot_written << " of " << hot_total;
}

TEST(JsonWriter, LeavesToProtobufWhatItDoesNotWriteAlike) {
  v1::RecognizeResponse response;
  std::string json;
  ASSERT_TRUE(WriteJson(response, json));
  EXPECT_EQ(json, R"({"instances":[]})");
  response.add_instances()->set_category("a<b");
  EXPECT_FALSE(WriteJson(response, json));
  response.mutable_instances(0)->set_category("Grüße");
  EXPECT_FALSE(WriteJson(response, json));
  response.mutable_instances(0)->set_category("a\"b\\c");
  ASSERT_TRUE(WriteJson(response, json));
  EXPECT_EQ(json, Protobufs(response));
  // A timestamp is a well-known type: protobuf's own.
  EXPECT_FALSE(WriteJson(v1::Job(), json));
}

}  // namespace
}  // namespace sightline::requests
