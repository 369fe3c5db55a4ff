#include "storage/records.h"

#include <openssl/evp.h>
#include <openssl/rand.h>

#include <array>
#include <chrono>
#include <set>
#include <utility>
#include <vector>

#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "google/protobuf/util/time_util.h"
#include "storage/status_macros.h"

namespace sightline::storage {
namespace {

std::string Hex(const unsigned char* data, size_t size) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * size);
  for (size_t i = 0; i < size; ++i) {
    out.push_back(kDigits[data[i] >> 4]);
    out.push_back(kDigits[data[i] & 0xf]);
  }
  return out;
}

}  // namespace

StatusOr<std::string> NewId(std::string_view prefix, int random_bytes) {
  std::vector<unsigned char> random(static_cast<size_t>(random_bytes));
  if (RAND_bytes(random.data(), random_bytes) != 1) {
    return Status(Code::kInternal, "RAND_bytes failed: no randomness for a new id");
  }
  return std::string(prefix) + Hex(random.data(), random.size());
}

StatusOr<std::string> DeterministicBytes(const google::protobuf::MessageLite& message) {
  std::string bytes;
  bool ok = false;
  {
    // The streams flush into `bytes` when they go out of scope.
    google::protobuf::io::StringOutputStream raw(&bytes);
    google::protobuf::io::CodedOutputStream coded(&raw);
    coded.SetSerializationDeterministic(true);
    ok = message.SerializeToCodedStream(&coded);
  }
  if (!ok) {
    return Status(Code::kInvalidArgument, "record too large to serialize (" +
                                              std::to_string(message.ByteSizeLong()) + " bytes)");
  }
  return bytes;
}

StatusOr<std::string> Sha256Hex(std::string_view bytes) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest;
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1) {
    return Status(Code::kInternal, "EVP_Digest(SHA-256) failed");
  }
  return Hex(digest.data(), size);
}

int64_t NowMicros() { return ToMicros(std::chrono::system_clock::now()); }

int64_t ToMicros(std::chrono::system_clock::time_point time) {
  return std::chrono::duration_cast<std::chrono::microseconds>(time.time_since_epoch()).count();
}

google::protobuf::Timestamp MicrosToTimestamp(int64_t micros) {
  return google::protobuf::util::TimeUtil::MicrosecondsToTimestamp(micros);
}

int64_t TimestampToMicros(const google::protobuf::Timestamp& timestamp) {
  return google::protobuf::util::TimeUtil::TimestampToMicroseconds(timestamp);
}

Status CheckName(std::string_view field, std::string_view name) {
  if (!name.empty()) return Status::Ok();
  return Status(Code::kInvalidArgument, std::string(field) + ": required");
}

Status CheckVersion(int64_t version) {
  if (version >= 0) return Status::Ok();
  return Status(Code::kInvalidArgument,
                "version: must be 0 (newest) or positive, got " + std::to_string(version));
}

int32_t CountObjects(const v1::Demonstration& demo) {
  std::set<std::pair<std::string_view, std::string_view>> objects;
  for (const v1::Snapshot& snapshot : demo.snapshots()) {
    for (const v1::ObjectObservation& object : snapshot.objects()) {
      objects.emplace(object.type(), object.id());
    }
  }
  return static_cast<int32_t>(objects.size());
}

StatusOr<std::string> ObjectTypesBytes(const v1::Demonstration& demo) {
  v1::Demonstration only_types;
  *only_types.mutable_object_types() = demo.object_types();
  return DeterministicBytes(only_types);
}

StatusOr<std::vector<std::string>> IdempotencyConflicts(const v1::Demonstration& stored,
                                                        const v1::Demonstration& upload) {
  std::vector<std::string> conflicts;
  if (stored.category() != upload.category()) conflicts.emplace_back("category");
  if (stored.source() != upload.source()) conflicts.emplace_back("source");
  // Both serialized here, by this build: bytes written by an older one are
  // never compared directly.
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string stored_types, ObjectTypesBytes(stored));
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string upload_types, ObjectTypesBytes(upload));
  if (stored_types != upload_types) conflicts.emplace_back("object_types");
  if (stored.sha256() != upload.sha256()) conflicts.emplace_back("snapshots");
  return conflicts;
}

StatusOr<std::string> ModelChecksumBytes(const v1::SceneModel& model) {
  if (model.sha256().empty() && !model.has_created_at()) return DeterministicBytes(model);
  v1::SceneModel cleared = model;  // models are large: copy only when needed
  cleared.clear_sha256();
  cleared.clear_created_at();
  return DeterministicBytes(cleared);
}

void ClearRelationPoses(v1::SceneModel& model) {
  for (v1::Ism& ism : *model.mutable_isms()) {
    for (v1::IsmMember& member : *ism.mutable_members()) {
      member.clear_relations();
    }
  }
}

}  // namespace sightline::storage
