#include "requests/json_reader.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

namespace sightline::requests {

namespace {

namespace pb = google::protobuf;
using Cpp = pb::FieldDescriptor::CppType;

// Deeper bodies are protobuf's to refuse (its limit is 100).
constexpr size_t kMaxDepth = 64;
constexpr int kMaxFields = 128;
constexpr int kMaxOneofs = 32;

// What the reader needs of a message type, resolved once: the field of each
// key protobuf accepts, and whether every field's kind is one it reads.
struct TypeInfo {
  bool readable = true;
  std::unordered_map<std::string, const pb::FieldDescriptor*> fields;
  // The TypeInfo of each message (or map value message) field, by field index.
  std::vector<const TypeInfo*> children;
};

bool ReadableScalar(const pb::FieldDescriptor& field) {
  switch (field.cpp_type()) {
    case Cpp::CPPTYPE_INT32:
    case Cpp::CPPTYPE_INT64:
    case Cpp::CPPTYPE_UINT32:
    case Cpp::CPPTYPE_UINT64:
    case Cpp::CPPTYPE_DOUBLE:
    case Cpp::CPPTYPE_BOOL:
    case Cpp::CPPTYPE_ENUM:
      return true;
    case Cpp::CPPTYPE_STRING:
      return field.type() == pb::FieldDescriptor::TYPE_STRING;
    default:
      return false;
  }
}

// Every TypeInfo ever built; types are those of the generated pool, which
// lives as long as the process.
class TypeInfos {
 public:
  const TypeInfo& Of(const pb::Descriptor& type) {
    std::lock_guard lock(mutex_);
    return Build(type);
  }

 private:
  TypeInfo& Build(const pb::Descriptor& type) {
    if (auto it = infos_.find(&type); it != infos_.end()) return *it->second;
    // Inserted before its fields are resolved: a recursive type finds itself.
    TypeInfo& info = *infos_.emplace(&type, std::make_unique<TypeInfo>()).first->second;
    info.children.resize(type.field_count(), nullptr);
    if (type.file()->package().rfind("google.protobuf", 0) == 0 ||
        type.field_count() > kMaxFields || type.oneof_decl_count() > kMaxOneofs ||
        type.extension_range_count() > 0) {
      info.readable = false;
    }
    // Protobuf looks a key up among the JSON names first, then as a field name.
    for (int i = 0; i < type.field_count(); ++i)
      info.fields.emplace(type.field(i)->json_name(), type.field(i));
    for (int i = 0; i < type.field_count(); ++i) {
      const pb::FieldDescriptor& field = *type.field(i);
      info.fields.emplace(field.name(), &field);
      const pb::FieldDescriptor* value = &field;
      if (field.is_map()) {
        const pb::FieldDescriptor* key = field.message_type()->map_key();
        if (key->type() != pb::FieldDescriptor::TYPE_STRING) info.readable = false;
        value = field.message_type()->map_value();
      }
      if (value->cpp_type() == Cpp::CPPTYPE_MESSAGE) {
        info.children[i] = &Build(*value->message_type());
      } else if (!ReadableScalar(*value)) {
        info.readable = false;
      }
    }
    return info;
  }

  std::mutex mutex_;
  std::map<const pb::Descriptor*, std::unique_ptr<TypeInfo>> infos_;
};

// True if `type` and every type it reaches are readable.
bool AllReadable(const TypeInfo& root) {
  std::set<const TypeInfo*> seen;
  std::vector<const TypeInfo*> open = {&root};
  while (!open.empty()) {
    const TypeInfo* info = open.back();
    open.pop_back();
    if (!seen.insert(info).second) continue;
    if (!info->readable) return false;
    for (const TypeInfo* child : info->children)
      if (child != nullptr) open.push_back(child);
  }
  return true;
}

TypeInfos& Infos() {
  static TypeInfos* infos = new TypeInfos;
  return *infos;
}

// The quoted integers read here: an optional minus and digits without
// leading zeros. Protobuf reads more spellings; those are left to it.
template <typename Int>
bool ParseQuotedInteger(const std::string& text, Int& value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  const char* digits = begin + (begin != end && *begin == '-' ? 1 : 0);
  if (digits == end || (*digits == '0' && digits + 1 != end)) return false;
  if (*begin == '-' && std::is_unsigned_v<Int>) return false;
  const auto [last, error] = std::from_chars(begin, end, value);
  return error == std::errc() && last == end;
}

template <typename Int>
bool InRange(long long value) {
  return value >= static_cast<long long>(std::numeric_limits<Int>::min()) &&
         static_cast<unsigned long long>(value) <=
             static_cast<unsigned long long>(std::numeric_limits<Int>::max());
}

// JSON integers up to this magnitude are doubles exactly; larger ones for a
// double field are left to protobuf.
constexpr double kExactInteger = 9007199254740992.0;  // 2^53

class Reader : public nlohmann::json_sax<nlohmann::json> {
 public:
  // Frames never move: a frame's fields are read while the next is added.
  explicit Reader(std::span<const ElementLimit> limits) : limits_(limits) {
    frames_.reserve(kMaxDepth);
  }

  JsonRead result = JsonRead::kNotHandled;
  const pb::FieldDescriptor* over_limit = nullptr;

  bool Start(pb::Message& message) {
    const TypeInfo& info = Infos().Of(*message.GetDescriptor());
    if (!AllReadable(info)) return false;
    root_ = &message;
    root_info_ = &info;
    return true;
  }

  bool start_object(std::size_t) override {
    if (frames_.size() >= kMaxDepth) return false;
    if (frames_.empty()) {
      if (root_ == nullptr) return false;
      frames_.emplace_back(root_, root_info_);
      return true;
    }
    Frame& frame = frames_.back();
    const pb::FieldDescriptor* field = nullptr;
    pb::Message* message = nullptr;
    if (frame.kind == Frame::kMessage) {
      field = frame.pending;
      if (field == nullptr) return false;
      if (field->is_map()) {
        frames_.emplace_back(frame.message, frame.info, Frame::kMap, field);
        return true;
      }
      if (field->is_repeated() || field->cpp_type() != Cpp::CPPTYPE_MESSAGE) return false;
      message = frame.message->GetReflection()->MutableMessage(frame.message, field);
    } else if (frame.kind == Frame::kRepeated) {
      field = frame.field;
      if (field->cpp_type() != Cpp::CPPTYPE_MESSAGE || !Count(frame)) return false;
      message = frame.message->GetReflection()->AddMessage(frame.message, field);
    } else {
      pb::Message* entry = MapEntry(frame);
      if (entry == nullptr) return false;
      field = frame.field->message_type()->map_value();
      if (field->cpp_type() != Cpp::CPPTYPE_MESSAGE) return false;
      message = entry->GetReflection()->MutableMessage(entry, field);
      frames_.emplace_back(message, Info(frame, *frame.field));
      return true;
    }
    frames_.emplace_back(message, Info(frame, *field));
    return true;
  }

  bool key(string_t& name) override {
    Frame& frame = frames_.back();
    if (frame.kind == Frame::kMap) {
      if (!frame.map_keys->insert(name).second) return false;
      frame.map_key = std::move(name);
      return true;
    }
    const auto it = frame.info->fields.find(name);
    if (it == frame.info->fields.end()) return false;
    const pb::FieldDescriptor* field = it->second;
    const int index = field->index();
    auto& word = frame.seen[index / 64];
    const std::uint64_t bit = std::uint64_t{1} << (index % 64);
    if (word & bit) return false;
    word |= bit;
    if (const pb::OneofDescriptor* oneof = field->real_containing_oneof()) {
      const std::uint32_t oneof_bit = std::uint32_t{1} << oneof->index();
      if (frame.oneofs & oneof_bit) return false;
      frame.oneofs |= oneof_bit;
    }
    frame.pending = field;
    return true;
  }

  bool end_object() override {
    frames_.pop_back();
    if (frames_.empty()) result = JsonRead::kRead;
    return true;
  }

  bool start_array(std::size_t) override {
    if (frames_.size() >= kMaxDepth || frames_.empty() || frames_.back().kind != Frame::kMessage)
      return false;
    Frame& frame = frames_.back();
    const pb::FieldDescriptor* field = frame.pending;
    if (field == nullptr || !field->is_repeated() || field->is_map()) return false;
    Frame array(frame.message, frame.info, Frame::kRepeated, field);
    if (frames_.size() == 1) {
      for (const ElementLimit& limit : limits_)
        if (limit.field == field) array.max = limit.max;
    }
    frames_.push_back(std::move(array));
    return true;
  }

  bool end_array() override {
    frames_.pop_back();
    return true;
  }

  bool null() override {
    if (frames_.empty() || frames_.back().kind != Frame::kMessage) return false;
    const pb::FieldDescriptor* field = frames_.back().pending;
    return field != nullptr && field->containing_oneof() == nullptr;
  }

  bool boolean(bool value) override {
    Target t;
    if (!Resolve(t) || t.field->cpp_type() != Cpp::CPPTYPE_BOOL) return false;
    const pb::Reflection& r = *t.message->GetReflection();
    t.repeated ? r.AddBool(t.message, t.field, value) : r.SetBool(t.message, t.field, value);
    return true;
  }

  bool number_integer(number_integer_t value) override { return Integer(value); }

  bool number_unsigned(number_unsigned_t value) override {
    if (value <= static_cast<number_unsigned_t>(std::numeric_limits<long long>::max()))
      return Integer(static_cast<long long>(value));
    Target t;
    if (!Resolve(t) || t.field->cpp_type() != Cpp::CPPTYPE_UINT64) return false;
    const pb::Reflection& r = *t.message->GetReflection();
    t.repeated ? r.AddUInt64(t.message, t.field, value) : r.SetUInt64(t.message, t.field, value);
    return true;
  }

  bool number_float(number_float_t value, const string_t&) override {
    Target t;
    if (!std::isfinite(value) || !Resolve(t) || t.field->cpp_type() != Cpp::CPPTYPE_DOUBLE)
      return false;
    SetDouble(t, value);
    return true;
  }

  bool string(string_t& value) override {
    Target t;
    if (!Resolve(t)) return false;
    const pb::Reflection& r = *t.message->GetReflection();
    switch (t.field->cpp_type()) {
      case Cpp::CPPTYPE_STRING:
        t.repeated ? r.AddString(t.message, t.field, std::move(value))
                   : r.SetString(t.message, t.field, std::move(value));
        return true;
      case Cpp::CPPTYPE_ENUM: {
        const pb::EnumValueDescriptor* named = t.field->enum_type()->FindValueByName(value);
        if (named == nullptr) return false;
        t.repeated ? r.AddEnumValue(t.message, t.field, named->number())
                   : r.SetEnumValue(t.message, t.field, named->number());
        return true;
      }
      case Cpp::CPPTYPE_DOUBLE:
        if (value == "NaN") {
          SetDouble(t, std::numeric_limits<double>::quiet_NaN());
        } else if (value == "Infinity") {
          SetDouble(t, std::numeric_limits<double>::infinity());
        } else if (value == "-Infinity") {
          SetDouble(t, -std::numeric_limits<double>::infinity());
        } else {
          return false;
        }
        return true;
      case Cpp::CPPTYPE_UINT64: {
        std::uint64_t parsed = 0;
        if (!ParseQuotedInteger(value, parsed)) return false;
        t.repeated ? r.AddUInt64(t.message, t.field, parsed)
                   : r.SetUInt64(t.message, t.field, parsed);
        return true;
      }
      case Cpp::CPPTYPE_INT32:
      case Cpp::CPPTYPE_INT64:
      case Cpp::CPPTYPE_UINT32: {
        long long parsed = 0;
        return ParseQuotedInteger(value, parsed) && SetInteger(t, parsed);
      }
      default:
        return false;
    }
  }

  bool binary(binary_t&) override { return false; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

 private:
  struct Frame {
    enum Kind { kMessage, kRepeated, kMap };
    Frame(pb::Message* message, const TypeInfo* info, Kind kind = kMessage,
          const pb::FieldDescriptor* field = nullptr)
        : message(message), info(info), kind(kind), field(field) {
      if (kind == kMap) map_keys = std::make_unique<std::set<std::string>>();
    }
    pb::Message* message;  // the message filled, or that owns the field
    const TypeInfo* info;  // the type of `message`
    Kind kind;
    const pb::FieldDescriptor* field;                   // kRepeated, kMap: the field
    const pb::FieldDescriptor* pending = nullptr;       // kMessage: the last key's field
    std::array<std::uint64_t, kMaxFields / 64> seen{};  // kMessage: fields given
    std::uint32_t oneofs = 0;                           // kMessage: oneofs given
    long long count = 0;                                // kRepeated: elements so far
    long long max = std::numeric_limits<long long>::max();
    std::string map_key;                              // kMap: the entry's key
    std::unique_ptr<std::set<std::string>> map_keys;  // kMap: keys so far
  };

  // Where a scalar goes: a singular field of a message, or one more element.
  struct Target {
    pb::Message* message;
    const pb::FieldDescriptor* field;
    bool repeated;
  };

  // The TypeInfo of the message `field` of `frame`'s type holds.
  static const TypeInfo* Info(const Frame& frame, const pb::FieldDescriptor& field) {
    return frame.info != nullptr ? frame.info->children[field.index()] : nullptr;
  }

  bool Count(Frame& frame) {
    if (++frame.count <= frame.max) return true;
    over_limit = frame.field;
    result = JsonRead::kOverLimit;
    return false;
  }

  pb::Message* MapEntry(Frame& frame) {
    pb::Message* entry = frame.message->GetReflection()->AddMessage(frame.message, frame.field);
    entry->GetReflection()->SetString(entry, frame.field->message_type()->map_key(),
                                      std::move(frame.map_key));
    return entry;
  }

  bool Resolve(Target& t) {
    if (frames_.empty()) return false;
    Frame& frame = frames_.back();
    switch (frame.kind) {
      case Frame::kMessage:
        if (frame.pending == nullptr || frame.pending->is_repeated()) return false;
        t = {frame.message, frame.pending, false};
        return true;
      case Frame::kRepeated:
        if (!Count(frame)) return false;
        t = {frame.message, frame.field, true};
        return true;
      case Frame::kMap:
        t = {MapEntry(frame), frame.field->message_type()->map_value(), false};
        return true;
    }
    return false;
  }

  void SetDouble(const Target& t, double value) {
    const pb::Reflection& r = *t.message->GetReflection();
    t.repeated ? r.AddDouble(t.message, t.field, value) : r.SetDouble(t.message, t.field, value);
  }

  bool Integer(long long value) {
    Target t;
    if (!Resolve(t)) return false;
    if (t.field->cpp_type() == Cpp::CPPTYPE_DOUBLE) {
      if (std::abs(static_cast<double>(value)) > kExactInteger) return false;
      SetDouble(t, static_cast<double>(value));
      return true;
    }
    if (t.field->cpp_type() == Cpp::CPPTYPE_ENUM) {
      if (!InRange<std::int32_t>(value) ||
          t.field->enum_type()->FindValueByNumber(static_cast<int>(value)) == nullptr)
        return false;
      const pb::Reflection& r = *t.message->GetReflection();
      t.repeated ? r.AddEnumValue(t.message, t.field, static_cast<int>(value))
                 : r.SetEnumValue(t.message, t.field, static_cast<int>(value));
      return true;
    }
    return SetInteger(t, value);
  }

  bool SetInteger(const Target& t, long long value) {
    const pb::Reflection& r = *t.message->GetReflection();
    switch (t.field->cpp_type()) {
      case Cpp::CPPTYPE_INT32:
        if (!InRange<std::int32_t>(value)) return false;
        t.repeated ? r.AddInt32(t.message, t.field, static_cast<std::int32_t>(value))
                   : r.SetInt32(t.message, t.field, static_cast<std::int32_t>(value));
        return true;
      case Cpp::CPPTYPE_INT64:
        t.repeated ? r.AddInt64(t.message, t.field, value) : r.SetInt64(t.message, t.field, value);
        return true;
      case Cpp::CPPTYPE_UINT32:
        if (!InRange<std::uint32_t>(value)) return false;
        t.repeated ? r.AddUInt32(t.message, t.field, static_cast<std::uint32_t>(value))
                   : r.SetUInt32(t.message, t.field, static_cast<std::uint32_t>(value));
        return true;
      case Cpp::CPPTYPE_UINT64:
        if (value < 0) return false;
        t.repeated ? r.AddUInt64(t.message, t.field, static_cast<std::uint64_t>(value))
                   : r.SetUInt64(t.message, t.field, static_cast<std::uint64_t>(value));
        return true;
      default:
        return false;
    }
  }

  std::span<const ElementLimit> limits_;
  pb::Message* root_ = nullptr;
  const TypeInfo* root_info_ = nullptr;
  std::vector<Frame> frames_;
};

}  // namespace

JsonRead ReadJson(std::string_view json, std::span<const ElementLimit> limits, pb::Message& message,
                  const pb::FieldDescriptor*& over_limit) {
  over_limit = nullptr;
  Reader reader(limits);
  if (!reader.Start(message)) return JsonRead::kNotHandled;
  const bool parsed =
      nlohmann::json::sax_parse(json, &reader, nlohmann::json::input_format_t::json, true);
  if (reader.result == JsonRead::kOverLimit) {
    over_limit = reader.over_limit;
    return JsonRead::kOverLimit;
  }
  return parsed && reader.result == JsonRead::kRead ? JsonRead::kRead : JsonRead::kNotHandled;
}

}  // namespace sightline::requests
