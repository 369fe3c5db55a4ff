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
#include <string_view>
#include <vector>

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
  // Timestamps as protobuf writes them (digits of the second in threes); one
  // out of its range is protobuf's to refuse.
  v1::SceneModel model;
  for (const int nanos : {0, 120'000'000, 120'500'000, 7}) {
    model.mutable_created_at()->set_seconds(1'766'656'800);
    model.mutable_created_at()->set_nanos(nanos);
    ASSERT_TRUE(WriteJson(model, json));
    EXPECT_EQ(json, Protobufs(model));
  }
  model.mutable_created_at()->set_seconds(-62'135'596'801);
  EXPECT_FALSE(WriteJson(model, json));
}

TEST(JsonWriter, InPiecesWritesTheSameJsonAPieceAtATime) {
  v1::RecognizeResponse response;
  for (int i = 0; i < 200; ++i) {
    v1::SceneInstance& instance = *response.add_instances();
    instance.set_category("category_" + std::to_string(i));
    instance.set_confidence(i / 200.0);
  }
  std::string whole;
  ASSERT_TRUE(WriteJson(response, whole));
  constexpr size_t kPiece = 512;
  std::vector<std::string> pieces;
  ASSERT_TRUE(WriteJsonInPieces(response, kPiece, [&](std::string_view piece) {
    pieces.emplace_back(piece);
    return true;
  }));
  std::string joined;
  for (const std::string& piece : pieces) joined += piece;
  EXPECT_EQ(joined, whole);
  EXPECT_GT(pieces.size(), whole.size() / (2 * kPiece));
  for (const std::string& piece : pieces) EXPECT_LT(piece.size(), 2 * kPiece);
  // A refused piece stops it; so does what is left to protobuf's printer.
  int taken = 0;
  EXPECT_FALSE(WriteJsonInPieces(response, kPiece, [&](std::string_view) { return ++taken < 3; }));
  EXPECT_EQ(taken, 3);
  response.mutable_instances(150)->set_category("Grüße");
  EXPECT_FALSE(WriteJsonInPieces(response, kPiece, [](std::string_view) { return true; }));
}

}  // namespace
}  // namespace sightline::requests
