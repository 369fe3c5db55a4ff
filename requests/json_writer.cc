#include "requests/json_writer.h"

#include <google/protobuf/timestamp.pb.h>
#include <google/protobuf/util/time_util.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string_view>
#include <vector>

namespace sightline::requests {

namespace {

namespace pb = google::protobuf;
using Cpp = pb::FieldDescriptor::CppType;

bool IsTimestamp(const pb::Descriptor& type) {
  return type.full_name() == "google.protobuf.Timestamp";
}

// A type as the writer needs it, resolved once: whether it handles every
// field of the type and of every type it reaches, and the order protobuf
// writes the fields in. That is declaration order, but for oneof members
// (and optional fields) other than messages, and timestamps: protobuf's
// tree of defaults leaves them out, and a set one is added after the
// others, in the order of the wire (field numbers).
struct TypeInfo {
  bool writable = true;
  std::vector<const pb::FieldDescriptor*> order;
};

class TypeInfos {
 public:
  const TypeInfo& Of(const pb::Descriptor& type) {
    std::lock_guard lock(mutex_);
    TypeInfo& info = Build(type);
    if (!checked_.contains(&type)) {
      std::set<const pb::Descriptor*> seen;
      info.writable = Closed(type, seen);
      checked_.insert(&type);
    }
    return info;
  }

 private:
  static bool Late(const pb::FieldDescriptor& field) {
    if (field.cpp_type() == Cpp::CPPTYPE_MESSAGE)
      return !field.is_repeated() && IsTimestamp(*field.message_type());
    return field.containing_oneof() != nullptr;
  }

  TypeInfo& Build(const pb::Descriptor& type) {
    if (auto it = infos_.find(&type); it != infos_.end()) return *it->second;
    TypeInfo& info = *infos_.emplace(&type, std::make_unique<TypeInfo>()).first->second;
    std::vector<const pb::FieldDescriptor*> late;
    for (int i = 0; i < type.field_count(); ++i)
      (Late(*type.field(i)) ? late : info.order).push_back(type.field(i));
    std::sort(late.begin(), late.end(), [](auto* a, auto* b) { return a->number() < b->number(); });
    info.order.insert(info.order.end(), late.begin(), late.end());
    return info;
  }

  // True if the writer handles every field of `type` and the types it reaches.
  static bool Closed(const pb::Descriptor& type, std::set<const pb::Descriptor*>& seen) {
    if (!seen.insert(&type).second) return true;
    if (IsTimestamp(type)) return true;
    if (type.file()->package().rfind("google.protobuf", 0) == 0 || type.extension_range_count() > 0)
      return false;
    for (int i = 0; i < type.field_count(); ++i) {
      const pb::FieldDescriptor* field = type.field(i);
      if (field->is_map()) {
        if (field->message_type()->map_key()->type() != pb::FieldDescriptor::TYPE_STRING)
          return false;
        field = field->message_type()->map_value();
      }
      switch (field->cpp_type()) {
        case Cpp::CPPTYPE_MESSAGE:
          if (!Closed(*field->message_type(), seen)) return false;
          break;
        case Cpp::CPPTYPE_STRING:  // text and bytes
          break;
        case Cpp::CPPTYPE_FLOAT:
          return false;
        default:
          break;
      }
    }
    return true;
  }

  std::mutex mutex_;
  std::map<const pb::Descriptor*, std::unique_ptr<TypeInfo>> infos_;
  std::set<const pb::Descriptor*> checked_;
};

TypeInfos& Infos() {
  static TypeInfos* infos = new TypeInfos;
  return *infos;
}

class Writer {
 public:
  // `write`, if given, takes the JSON in pieces of about `piece` bytes as
  // it grows, between the elements of repeated fields.
  Writer(std::string& out, size_t piece = 0, const PieceWriter* write = nullptr)
      : out_(out), piece_(piece), write_(write) {}

  // Hands what is written so far to `write`; false if it refused.
  bool Spill() {
    if (write_ == nullptr || out_.empty()) return true;
    if (!(*write_)(out_)) return false;
    out_.clear();
    return true;
  }

  bool Message(const pb::Message& message) {
    const pb::Reflection& r = *message.GetReflection();
    if (IsTimestamp(*message.GetDescriptor())) return Timestamp(message);
    out_ += '{';
    bool first = true;
    for (const pb::FieldDescriptor* f : Infos().Of(*message.GetDescriptor()).order) {
      const pb::FieldDescriptor& field = *f;
      // Protobuf leaves out a oneof member (or optional field) that is not
      // set, and a message that is not there; every other field it writes.
      if (!field.is_repeated() &&
          (field.containing_oneof() != nullptr || field.cpp_type() == Cpp::CPPTYPE_MESSAGE) &&
          !r.HasField(message, &field))
        continue;
      if (!first) out_ += ',';
      first = false;
      out_ += '"';
      out_ += field.json_name();
      out_ += "\":";
      if (field.is_map()) {
        if (!Map(message, field)) return false;
      } else if (field.is_repeated()) {
        out_ += '[';
        const int n = r.FieldSize(message, &field);
        for (int k = 0; k < n; ++k) {
          if (k > 0) out_ += ',';
          if (!Value(message, field, k)) return false;
          if (out_.size() >= piece_ && !Spill()) return false;
        }
        out_ += ']';
      } else if (!Value(message, field, -1)) {
        return false;
      }
    }
    out_ += '}';
    return true;
  }

 private:
  bool Map(const pb::Message& message, const pb::FieldDescriptor& field) {
    const pb::Reflection& r = *message.GetReflection();
    const int n = r.FieldSize(message, &field);
    if (n > 1) return false;
    out_ += '{';
    if (n == 1) {
      const pb::Message& entry = r.GetRepeatedMessage(message, &field, 0);
      const pb::Descriptor& type = *field.message_type();
      if (!String(entry.GetReflection()->GetString(entry, type.map_key()))) return false;
      out_ += ':';
      if (!Value(entry, *type.map_value(), -1)) return false;
    }
    out_ += '}';
    return true;
  }

  // The value of `field` (element `index` of a repeated one, -1 for a
  // singular one).
  bool Value(const pb::Message& message, const pb::FieldDescriptor& field, int index) {
    const pb::Reflection& r = *message.GetReflection();
    const bool repeated = index >= 0;
    switch (field.cpp_type()) {
      case Cpp::CPPTYPE_MESSAGE:
        return Message(repeated ? r.GetRepeatedMessage(message, &field, index)
                                : r.GetMessage(message, &field));
      case Cpp::CPPTYPE_STRING: {
        std::string scratch;
        const std::string& text =
            repeated ? r.GetRepeatedStringReference(message, &field, index, &scratch)
                     : r.GetStringReference(message, &field, &scratch);
        if (field.type() == pb::FieldDescriptor::TYPE_BYTES) {
          Base64(text);
          return true;
        }
        return String(text);
      }
      case Cpp::CPPTYPE_INT32:
        Number(repeated ? r.GetRepeatedInt32(message, &field, index) : r.GetInt32(message, &field));
        return true;
      case Cpp::CPPTYPE_UINT32:
        Number(repeated ? r.GetRepeatedUInt32(message, &field, index)
                        : r.GetUInt32(message, &field));
        return true;
      case Cpp::CPPTYPE_INT64:
        out_ += '"';
        Number(repeated ? r.GetRepeatedInt64(message, &field, index) : r.GetInt64(message, &field));
        out_ += '"';
        return true;
      case Cpp::CPPTYPE_UINT64:
        out_ += '"';
        Number(repeated ? r.GetRepeatedUInt64(message, &field, index)
                        : r.GetUInt64(message, &field));
        out_ += '"';
        return true;
      case Cpp::CPPTYPE_DOUBLE:
        Double(repeated ? r.GetRepeatedDouble(message, &field, index)
                        : r.GetDouble(message, &field));
        return true;
      case Cpp::CPPTYPE_BOOL:
        out_ += (repeated ? r.GetRepeatedBool(message, &field, index) : r.GetBool(message, &field))
                    ? "true"
                    : "false";
        return true;
      case Cpp::CPPTYPE_ENUM: {
        const int number = repeated ? r.GetRepeatedEnumValue(message, &field, index)
                                    : r.GetEnumValue(message, &field);
        const pb::EnumValueDescriptor* value = field.enum_type()->FindValueByNumber(number);
        if (value == nullptr) return false;
        return String(value->name());
      }
      case Cpp::CPPTYPE_FLOAT:
        return false;
    }
    return false;
  }

  // As protobuf writes a timestamp: RFC 3339 in UTC with 0, 3, 6 or 9
  // digits of the second; one out of its range is left to protobuf.
  bool Timestamp(const pb::Message& message) {
    const pb::Reflection& r = *message.GetReflection();
    const pb::Descriptor& type = *message.GetDescriptor();
    pb::Timestamp timestamp;
    timestamp.set_seconds(r.GetInt64(message, type.FindFieldByNumber(1)));
    timestamp.set_nanos(r.GetInt32(message, type.FindFieldByNumber(2)));
    if (timestamp.seconds() < pb::util::TimeUtil::kTimestampMinSeconds ||
        timestamp.seconds() > pb::util::TimeUtil::kTimestampMaxSeconds || timestamp.nanos() < 0 ||
        timestamp.nanos() > 999'999'999)
      return false;
    out_ += '"';
    out_ += pb::util::TimeUtil::ToString(timestamp);
    out_ += '"';
    return true;
  }

  // As protobuf writes bytes: standard base64, padded.
  void Base64(std::string_view bytes) {
    static constexpr char kDigits[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    out_ += '"';
    size_t i = 0;
    for (; i + 3 <= bytes.size(); i += 3) {
      const uint32_t v = uint32_t(uint8_t(bytes[i])) << 16 | uint32_t(uint8_t(bytes[i + 1])) << 8 |
                         uint8_t(bytes[i + 2]);
      for (const int shift : {18, 12, 6, 0}) out_ += kDigits[(v >> shift) & 63];
    }
    if (const size_t left = bytes.size() - i; left > 0) {
      uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
      if (left == 2) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
      out_ += kDigits[(v >> 18) & 63];
      out_ += kDigits[(v >> 12) & 63];
      out_ += left == 2 ? kDigits[(v >> 6) & 63] : '=';
      out_ += '=';
    }
    out_ += '"';
  }

  // Printable ASCII, with the two escapes every JSON printer agrees on.
  bool String(std::string_view text) {
    out_ += '"';
    for (const char c : text) {
      if (c < 0x20 || c > 0x7e || c == '<' || c == '>' || c == '&' || c == '\'') return false;
      if (c == '"' || c == '\\') out_ += '\\';
      out_ += c;
    }
    out_ += '"';
    return true;
  }

  template <typename Int>
  void Number(Int value) {
    char buffer[24];
    const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
    out_.append(buffer, end);
  }

  // As protobuf's SimpleDtoa: 15 significant digits if they read back as the
  // same double, else 17; not finite, a quoted name.
  void Double(double value) {
    if (std::isnan(value)) {
      out_ += "\"NaN\"";
      return;
    }
    if (std::isinf(value)) {
      out_ += value > 0 ? "\"Infinity\"" : "\"-Infinity\"";
      return;
    }
    char buffer[32];
    auto written =
        std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 15);
    double back = 0;
    std::from_chars(buffer, written.ptr, back);
    if (back != value) {
      written =
          std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
    }
    out_.append(buffer, written.ptr);
  }

  std::string& out_;
  const size_t piece_;
  const PieceWriter* write_;
};

}  // namespace

bool WriteJson(const pb::Message& message, std::string& json) {
  json.clear();
  if (!Infos().Of(*message.GetDescriptor()).writable) return false;
  Writer writer(json);
  return writer.Message(message);
}

bool WriteJsonInPieces(const pb::Message& message, size_t piece, const PieceWriter& write) {
  if (!Infos().Of(*message.GetDescriptor()).writable) return false;
  std::string buffer;
  buffer.reserve(piece + piece / 2);
  Writer writer(buffer, piece, &write);
  return writer.Message(message) && writer.Spill();
}

}  // namespace sightline::requests
