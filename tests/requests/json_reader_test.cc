// requests/json_reader.h against protobuf's own JSON parser: wherever the
// reader reads a body, protobuf must accept it and make the same message,
// byte for byte, on random messages of every request type of the API, on
// mangled copies of them, and on the bundled and shared real requests.
#include "requests/json_reader.h"

#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "formats/demonstration_file.h"
#include "requests/http_transcoder.h"
#include "requests/validation.h"
#include "sightline/v1/admin.pb.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/search.pb.h"
#include "tests/requests/random_message.h"
#include "tests/support/build_paths.h"
#include "tests/support/real_data.h"
#include "tests/support/scene_data.h"

namespace sightline::requests {
namespace {

namespace pb = google::protobuf;
using Cpp = pb::FieldDescriptor::CppType;

std::unique_ptr<pb::Message> New(const pb::Descriptor& type) {
  return std::unique_ptr<pb::Message>(
      pb::MessageFactory::generated_factory()->GetPrototype(&type)->New());
}

// Map entries in key order: equal messages give equal bytes.
std::string Bytes(const pb::Message& message) {
  std::string bytes;
  pb::io::StringOutputStream stream(&bytes);
  pb::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  coded.Trim();
  return bytes;
}

// What the reader makes of `json`, and what protobuf does.
struct Outcome {
  JsonRead read;
  std::string read_bytes;
  bool protobuf_ok;
  std::string protobuf_bytes;
  std::string protobuf_error;
};

Outcome Both(const pb::Descriptor& type, const std::string& json,
             std::span<const ElementLimit> limits = {}) {
  Outcome outcome;
  auto read = New(type);
  const pb::FieldDescriptor* over = nullptr;
  outcome.read = ReadJson(json, limits, *read, over);
  outcome.read_bytes = Bytes(*read);
  auto parsed = New(type);
  pb::util::JsonParseOptions options;
  const auto status = pb::util::JsonStringToMessage(json, parsed.get(), options);
  outcome.protobuf_ok = status.ok();
  outcome.protobuf_error = std::string(status.message());
  outcome.protobuf_bytes = Bytes(*parsed);
  return outcome;
}

std::string ToJson(const pb::Message& message, RandomFill& random) {
  pb::util::JsonPrintOptions options;
  options.preserve_proto_field_names = random.Chance(0.3);
  options.always_print_primitive_fields = random.Chance(0.3);
  options.always_print_enums_as_ints = random.Chance(0.3);
  std::string json;
  const auto printed = pb::util::MessageToJsonString(message, &json, options);
  EXPECT_TRUE(printed.ok()) << message.GetDescriptor()->full_name() << ": " << printed.message();
  return json;
}

// The reader reads a body only as protobuf does.
void ExpectAgrees(const pb::Descriptor& type, const std::string& json, int& read) {
  const Outcome o = Both(type, json);
  if (o.read != JsonRead::kRead) return;
  ++read;
  ASSERT_TRUE(o.protobuf_ok) << type.full_name() << " " << json << ": protobuf refuses it ("
                             << o.protobuf_error << "), the reader reads it";
  ASSERT_EQ(o.read_bytes, o.protobuf_bytes) << type.full_name() << " " << json;
}

TEST(JsonReader, ReadsRandomRequestsOfEveryTypeAsProtobufDoes) {
  const auto types = MethodTypes(true);
  for (const pb::Descriptor* linked :
       {v1::LearnRequest::descriptor(), v1::CreateTokenRequest::descriptor()})
    ASSERT_NE(std::find(types.begin(), types.end(), linked), types.end()) << linked->full_name();
  RandomFill random(30);
  int read = 0;
  int total = 0;
  for (const pb::Descriptor* type : MethodTypes(true)) {
    int read_of_type = 0;
    for (int i = 0; i < 60; ++i) {
      auto message = New(*type);
      random.Fill(*message, 4);
      const std::string json = ToJson(*message, random);
      ExpectAgrees(*type, json, read_of_type);
      if (HasFatalFailure()) return;
      ++total;
    }
    read += read_of_type;
  }
  // Most of the API is read without protobuf's parser (what falls back:
  // well-known types such as ImportModel's timestamps).
  EXPECT_GT(read, total * 8 / 10) << read << " of " << total;
}

// A few bytes of a valid body changed the ways clients get bodies wrong.
std::string Mangle(std::string json, RandomFill& random) {
  static const std::vector<std::string> kValues = {"null",
                                                   "true",
                                                   "\"x\"",
                                                   "[]",
                                                   "{}",
                                                   "[[1]]",
                                                   "2147483648",
                                                   "-2147483649",
                                                   "-1",
                                                   "1.5",
                                                   "1e2",
                                                   "1e400",
                                                   "\"12\"",
                                                   "\"012\"",
                                                   "\" 1\"",
                                                   "\"-0\"",
                                                   "\"1e2\"",
                                                   "\"NaN\"",
                                                   "\"Infinity\"",
                                                   "\"-Infinity\"",
                                                   "\"nan\"",
                                                   "18446744073709551616",
                                                   "-0",
                                                   "0.0",
                                                   "9007199254740993",
                                                   "\"ROLE_ROBOT\"",
                                                   "\"role_robot\"",
                                                   "7",
                                                   "\"\\ud800\"",
                                                   "\"\xff\""};
  const int kind = random.Uniform(0, 5);
  if (json.size() < 2) return json;
  const size_t at = static_cast<size_t>(random.Uniform(1, static_cast<int>(json.size()) - 1));
  switch (kind) {
    case 0:  // truncated
      return json.substr(0, at);
    case 1: {  // a value replaced
      const size_t colon = json.find(':', at);
      if (colon == std::string::npos) return json;
      size_t end = colon + 1;
      int nesting = 0;
      bool in_string = false;
      for (; end < json.size(); ++end) {
        const char c = json[end];
        if (in_string) {
          if (c == '\\')
            ++end;
          else if (c == '"')
            in_string = false;
          continue;
        }
        if (c == '"')
          in_string = true;
        else if (c == '{' || c == '[')
          ++nesting;
        else if ((c == '}' || c == ']') && nesting-- == 0)
          break;
        else if (c == ',' && nesting == 0)
          break;
      }
      return json.substr(0, colon + 1) + random.Pick(kValues) +
             json.substr(std::min(end, json.size()));
    }
    case 2: {  // a key given twice
      const size_t quote = json.find("\":", at);
      const size_t open = quote == std::string::npos ? quote : json.rfind('"', quote - 1);
      if (open == std::string::npos) return json;
      const std::string key = json.substr(open, quote - open + 1);
      const size_t brace = json.rfind('{', open);
      if (brace == std::string::npos) return json;
      return json.substr(0, brace + 1) + key + ":" + random.Pick(kValues) + "," +
             json.substr(brace + 1);
    }
    case 3: {  // an unknown or respelled key
      const size_t quote = json.find("\":", at);
      if (quote == std::string::npos) return json;
      return json.substr(0, quote) + random.Pick(std::vector<std::string>{"X", "_", "Id", ""}) +
             json.substr(quote);
    }
    case 4:  // a byte replaced
      json[at] = random.Pick(
          std::vector<char>{'{', '}', '[', ']', ',', ':', '"', '0', '-', 'e', ' ', '\\', 'n'});
      return json;
    default:  // a value inserted into an array
      if (const size_t bracket = json.find('[', at); bracket != std::string::npos)
        return json.substr(0, bracket + 1) + random.Pick(kValues) + "," + json.substr(bracket + 1);
      return json;
  }
}

TEST(JsonReader, MangledBodiesAreReadOnlyWhereProtobufReadsThemAlike) {
  RandomFill random(31);
  int read = 0;
  int total = 0;
  for (const pb::Descriptor* type : MethodTypes(true)) {
    for (int i = 0; i < 150; ++i) {
      auto message = New(*type);
      random.Fill(*message, 3);
      std::string json = ToJson(*message, random);
      for (int m = random.Uniform(1, 2); m > 0; --m) json = Mangle(json, random);
      ExpectAgrees(*type, json, read);
      if (HasFatalFailure()) return;
      ++total;
    }
  }
  // Mangling leaves many bodies valid; some must reach the comparison.
  EXPECT_GT(read, total / 10) << read << " of " << total;
}

TEST(JsonReader, EdgeValuesAreReadOnlyWhereProtobufReadsThemAlike) {
  const pb::Descriptor& recognize = *v1::RecognizeRequest::descriptor();
  const pb::Descriptor& predict = *v1::PredictPosesRequest::descriptor();
  const pb::Descriptor& upload = *v1::UploadDemonstrationRequest::descriptor();
  int read = 0;
  for (
      const std::string& json : {
          std::string(
              R"({"objects":[{"type":"Cup","pose":{"position":{"x":"NaN","y":"Infinity","z":"-Infinity"}}}]})"),
          std::string(
              R"({"objects":[{"type":"Cup","pose":{"position":{"x":1,"y":-0,"z":-0.0}}}]})"),
          std::string(R"({"objects":[{"type":"Cup","pose":{"position":{"x":9007199254740993}}}]})"),
          std::string(R"({"objects":[{"type":"Cup","pose":{"position":{"x":1e400}}}]})"),
          std::string(
              R"({"objects":null,"categories":null,"parameters":null,"modelVersions":null})"),
          std::string(R"({"objects":[null]})"),
          std::string(R"({"objects":{}})"),
          std::string(R"({"objects":[[]]})"),
          std::string(R"({"categories":"a"})"),
          std::string(R"({"modelVersions":{"a":"12","b":-3,"a":4}})"),
          std::string(R"({"modelVersions":{"a":"12","b":-3}})"),
          std::string(R"({"model_versions":{"a":"9223372036854775808"}})"),
          std::string(R"({"maxInstancesPerCategory":"7","minConfidence":"0.5"})"),
          std::string(R"({"maxInstancesPerCategory":7.0})"),
          std::string(R"({"max_instances_per_category":-1,"maxInstancesPerCategory":2})"),
          std::string(R"({"objects":[{"type":"Cup"}],"objects":[{"type":"Plate"}]})"),
          std::string(R"({"objects":[{"type":"Cup","type":"Plate"}]})"),
          std::string(R"({"objects":[{"type":"\u00e9\ud83d\ude00\u0000"}]})"),
          std::string(R"({"objects":[{"type":1}]})"),
          std::string(R"({"objects":[{"type":true}]})"),
          std::string(R"({"objects":[{"confidence":true}]})"),
          std::string(R"({"objects":[{"confidence":"1"}]})"),
          std::string(R"({"unknown":1})"),
          std::string(R"({"@type":"x"})"),
          std::string(R"({})"),
          std::string(R"( { } )"),
          std::string(R"({} {})"),
          std::string(R"([])"),
          std::string(R"(null)"),
          std::string(""),
      }) {
    for (const pb::Descriptor* type : {&recognize, &predict, &upload}) {
      ExpectAgrees(*type, json, read);
      if (HasFatalFailure()) return;
    }
  }
  EXPECT_GT(read, 5);
}

// Every Recognize and upload body a client of the bundled examples and of
// the shared data would send.
TEST(JsonReader, ReadsRealRequestsAsProtobufDoes) {
  std::vector<formats::DemonstrationUpload> scenes =
      formats::ParseDemonstrationJson(testing::ReadFile(testing::ExamplesDir() / "breakfast.json"));
  if (const auto data = testing::RealDataDir()) {
    for (auto& scene : formats::ParseDemonstrationJson(
             testing::ReadFile(*data / "demonstrations" / "story_1.json")))
      scenes.push_back(std::move(scene));
  }
  RandomFill random(32);
  int read = 0;
  int total = 0;
  for (const auto& scene : scenes) {
    v1::UploadDemonstrationRequest header;
    *header.mutable_header() = scene.header;
    ExpectAgrees(*header.GetDescriptor(), ToJson(header, random), read);
    ++total;
    for (size_t s = 0; s < scene.snapshots.size(); s += 1 + scene.snapshots.size() / 40) {
      v1::RecognizeRequest request;
      *request.mutable_objects() = scene.snapshots[s].objects();
      ExpectAgrees(*request.GetDescriptor(), ToJson(request, random), read);
      ++total;
      if (HasFatalFailure()) return;
    }
  }
  const std::string body =
      testing::ReadFile(testing::ExamplesDir() / "http" / "recognize_breakfast_partial.json");
  ExpectAgrees(*v1::RecognizeRequest::descriptor(), body, read);
  ++total;
  EXPECT_EQ(read, total);
}

std::string Objects(int n) {
  std::string json = R"({"categories":["a"],"objects":[)";
  for (int i = 0; i < n; ++i) json += std::string(i ? "," : "") + R"({"type":"Cup","id":"1"})";
  return json + "]}";
}

TEST(JsonReader, StopsAtTheFirstElementOverALimit) {
  const pb::FieldDescriptor* objects =
      v1::RecognizeRequest::descriptor()->FindFieldByName("objects");
  const ElementLimit limits[] = {{objects, 3}};
  v1::RecognizeRequest request;
  const pb::FieldDescriptor* over = nullptr;
  EXPECT_EQ(ReadJson(Objects(3), limits, request, over), JsonRead::kRead);
  EXPECT_EQ(request.objects_size(), 3);

  request.Clear();
  EXPECT_EQ(ReadJson(Objects(1000), limits, request, over), JsonRead::kOverLimit);
  EXPECT_EQ(over, objects);
  EXPECT_EQ(request.objects_size(), 3) << "materialised past the limit";

  // Nothing after the element too many is read: not even that it is malformed.
  request.Clear();
  const std::string cut = Objects(4).substr(0, Objects(4).size() - 12) + "garbage";
  EXPECT_EQ(ReadJson(cut, limits, request, over), JsonRead::kOverLimit);

  // A limit holds for its own field, at the top of the request only.
  const ElementLimit categories[] = {
      {v1::RecognizeRequest::descriptor()->FindFieldByName("categories"), 1}};
  request.Clear();
  EXPECT_EQ(ReadJson(Objects(5), categories, request, over), JsonRead::kRead);
}

TEST(JsonToRequests, RefusesTooManyObjectsNamingTheFieldAndTheFlag) {
  Limits limits;
  limits.max_objects_per_request.value = 3;
  const auto counted = CountedFields(limits);
  const pb::MethodDescriptor& recognize = *pb::DescriptorPool::generated_pool()->FindMethodByName(
      "sightline.v1.RecognitionService.Recognize");
  std::vector<std::string> requests;
  const grpc::Status refused = JsonToRequests(recognize, Objects(4), counted, requests);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(refused.error_message(),
            "objects: more than 3 objects exceed the limit of 3 (--max-objects)");
  EXPECT_TRUE(JsonToRequests(recognize, Objects(3), counted, requests).ok());
  // Without the limits the gateway would forward it, and validation refuse it.
  ASSERT_TRUE(JsonToRequests(recognize, Objects(4), {}, requests).ok());
  v1::RecognizeRequest request;
  ASSERT_TRUE(request.ParseFromString(requests.at(0)));
  EXPECT_EQ(ValidateRecognize(request, limits).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

// Each counted field is one its request's validation refuses above the limit.
TEST(CountedFields, NameRepeatedFieldsTheirValidationLimits) {
  Limits limits;
  for (Limit* limit : limits.Settable()) limit->value = 2;
  for (const CountedField& counted : CountedFields(limits)) {
    ASSERT_NE(counted.field, nullptr);
    EXPECT_TRUE(counted.field->is_repeated()) << counted.field->full_name();
    EXPECT_EQ(counted.limit.value, 2) << counted.field->full_name();
    EXPECT_FALSE(counted.what.empty());
  }
}

}  // namespace
}  // namespace sightline::requests
