#pragma once
// Random protobuf messages for the JSON mapping tests: every field kind by
// reflection, with values near every edge the mapping has.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace sightline::requests {

// The request (`inputs`) or response types of every method of the API.
inline std::vector<const google::protobuf::Descriptor*> MethodTypes(bool inputs) {
  std::vector<const google::protobuf::Descriptor*> types;
  std::set<const google::protobuf::Descriptor*> seen;
  for (const char* name : {"sightline/v1/recognition.proto", "sightline/v1/search.proto",
                           "sightline/v1/demonstration.proto", "sightline/v1/model.proto",
                           "sightline/v1/admin.proto"}) {
    const google::protobuf::FileDescriptor* file =
        google::protobuf::DescriptorPool::generated_pool()->FindFileByName(name);
    if (file == nullptr) continue;
    for (int s = 0; s < file->service_count(); ++s) {
      for (int m = 0; m < file->service(s)->method_count(); ++m) {
        const google::protobuf::MethodDescriptor* method = file->service(s)->method(m);
        const google::protobuf::Descriptor* type =
            inputs ? method->input_type() : method->output_type();
        if (seen.insert(type).second) types.push_back(type);
      }
    }
  }
  return types;
}

// Fills `message` with random values by reflection, `depth` levels of
// messages deep; values near every edge the JSON mapping has.
class RandomFill {
  using Cpp = google::protobuf::FieldDescriptor::CppType;

 public:
  explicit RandomFill(unsigned seed) : random_(seed) {}

  void Fill(google::protobuf::Message& message, int depth) {
    const google::protobuf::Descriptor& type = *message.GetDescriptor();
    const google::protobuf::Reflection& r = *message.GetReflection();
    if (type.full_name() == "google.protobuf.Timestamp") {
      r.SetInt64(&message, type.FindFieldByName("seconds"), Uniform(0, 2000000000));
      r.SetInt32(&message, type.FindFieldByName("nanos"), Uniform(0, 999999999));
      return;
    }
    for (int i = 0; i < type.field_count(); ++i) {
      const google::protobuf::FieldDescriptor& field = *type.field(i);
      if (!Chance(0.6)) continue;
      if (field.real_containing_oneof() != nullptr && Chance(0.5)) continue;
      if (field.is_repeated()) {
        const int n = Uniform(0, 3);
        for (int k = 0; k < n; ++k) {
          if (field.cpp_type() == Cpp::CPPTYPE_MESSAGE) {
            if (depth <= 0) break;
            google::protobuf::Message* element = r.AddMessage(&message, &field);
            if (field.is_map()) {
              const google::protobuf::Descriptor& entry = *field.message_type();
              element->GetReflection()->SetString(element, entry.map_key(), String());
              SetSingular(*element, *entry.map_value(), depth - 1);
            } else {
              Fill(*element, depth - 1);
            }
          } else {
            AddScalar(message, field);
          }
        }
      } else {
        SetSingular(message, field, depth);
      }
    }
  }

  bool Chance(double p) { return std::uniform_real_distribution<double>(0, 1)(random_) < p; }
  int Uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(random_); }
  template <typename T>
  const T& Pick(const std::vector<T>& values) {
    return values[static_cast<size_t>(Uniform(0, static_cast<int>(values.size()) - 1))];
  }

  std::string String() {
    static const std::vector<std::string> kStrings = {
        "",         "Cup",   "Gedeck_Ende", "a b", "\"quoted\"", "back\\slash", "tab\tnew\nline",
        "\x01\x1f", "Grüße", "日本",        "😀",   "id.7",       "0",           "-1",
        "NaN",      "null"};
    if (Chance(0.05)) {  // every printable ASCII character the writer writes itself
      std::string printable;
      for (char c = 0x20; c < 0x7f; ++c)
        if (c != '<' && c != '>' && c != '&' && c != '\'') printable += c;
      return printable;
    }
    std::string s = Pick(kStrings);
    if (Chance(0.3)) s += std::to_string(Uniform(0, 1000000));
    return s;
  }

  double Double() {
    static const std::vector<double> kDoubles = {0.0,
                                                 -0.0,
                                                 1.0,
                                                 -1.5,
                                                 0.1,
                                                 1e-300,
                                                 4.9e-324,
                                                 1.7976931348623157e308,
                                                 -2.5e17,
                                                 9007199254740993.0,
                                                 std::numeric_limits<double>::quiet_NaN(),
                                                 std::numeric_limits<double>::infinity(),
                                                 -std::numeric_limits<double>::infinity(),
                                                 3.0,
                                                 123456789.0};
    if (Chance(0.5)) return std::normal_distribution<double>(0, Chance(0.5) ? 1 : 1e6)(random_);
    return Pick(kDoubles);
  }

  long long Int64() {
    static const std::vector<long long> kInts = {0,
                                                 1,
                                                 -1,
                                                 2147483647,
                                                 -2147483648LL,
                                                 9007199254740993LL,
                                                 std::numeric_limits<long long>::max(),
                                                 std::numeric_limits<long long>::min()};
    if (Chance(0.5)) return Uniform(-1000, 1000);
    return Pick(kInts);
  }

 private:
  void SetSingular(google::protobuf::Message& message,
                   const google::protobuf::FieldDescriptor& field, int depth) {
    const google::protobuf::Reflection& r = *message.GetReflection();
    switch (field.cpp_type()) {
      case Cpp::CPPTYPE_MESSAGE:
        if (depth > 0) Fill(*r.MutableMessage(&message, &field), depth - 1);
        return;
      case Cpp::CPPTYPE_INT32:
        return r.SetInt32(&message, &field, static_cast<std::int32_t>(Int64()));
      case Cpp::CPPTYPE_INT64:
        return r.SetInt64(&message, &field, Int64());
      case Cpp::CPPTYPE_UINT32:
        return r.SetUInt32(&message, &field, static_cast<std::uint32_t>(Int64()));
      case Cpp::CPPTYPE_UINT64:
        return r.SetUInt64(&message, &field, static_cast<std::uint64_t>(Int64()));
      case Cpp::CPPTYPE_DOUBLE:
        return r.SetDouble(&message, &field, Double());
      case Cpp::CPPTYPE_FLOAT:
        return r.SetFloat(&message, &field, static_cast<float>(Uniform(-100, 100)) / 8);
      case Cpp::CPPTYPE_BOOL:
        return r.SetBool(&message, &field, Chance(0.5));
      case Cpp::CPPTYPE_ENUM:
        return r.SetEnumValue(
            &message, &field,
            field.enum_type()->value(Uniform(0, field.enum_type()->value_count() - 1))->number());
      case Cpp::CPPTYPE_STRING:
        return r.SetString(&message, &field, String());
    }
  }

  void AddScalar(google::protobuf::Message& message,
                 const google::protobuf::FieldDescriptor& field) {
    const google::protobuf::Reflection& r = *message.GetReflection();
    switch (field.cpp_type()) {
      case Cpp::CPPTYPE_INT32:
        return r.AddInt32(&message, &field, static_cast<std::int32_t>(Int64()));
      case Cpp::CPPTYPE_INT64:
        return r.AddInt64(&message, &field, Int64());
      case Cpp::CPPTYPE_UINT32:
        return r.AddUInt32(&message, &field, static_cast<std::uint32_t>(Int64()));
      case Cpp::CPPTYPE_UINT64:
        return r.AddUInt64(&message, &field, static_cast<std::uint64_t>(Int64()));
      case Cpp::CPPTYPE_DOUBLE:
        return r.AddDouble(&message, &field, Double());
      case Cpp::CPPTYPE_FLOAT:
        return r.AddFloat(&message, &field, static_cast<float>(Uniform(-100, 100)) / 8);
      case Cpp::CPPTYPE_BOOL:
        return r.AddBool(&message, &field, Chance(0.5));
      case Cpp::CPPTYPE_ENUM:
        return r.AddEnumValue(
            &message, &field,
            field.enum_type()->value(Uniform(0, field.enum_type()->value_count() - 1))->number());
      case Cpp::CPPTYPE_STRING:
        return r.AddString(&message, &field, String());
      case Cpp::CPPTYPE_MESSAGE:
        return;
    }
  }

  std::mt19937 random_;
};

}  // namespace sightline::requests
