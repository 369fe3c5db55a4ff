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

// "<kind> '<name>' version <version>", as the messages about a versioned
// record name it.
std::string Describe(std::string_view kind, std::string_view name, int64_t version) {
  return std::string(kind) + " '" + std::string(name) + "' version " + std::to_string(version);
}

Status VersionNotFound(std::string_view kind, std::string_view name, int64_t version) {
  if (version == 0) return NotFound(kind, name);
  return Status(Code::kNotFound, Describe(kind, name, version) + " not found");
}

Status DemonstrationDataLoss(std::string_view id, std::string_view what) {
  return Status(Code::kDataLoss, "demonstration " + std::string(id) + ": " + std::string(what));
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

Status NotFound(std::string_view kind, std::string_view key) {
  return Status(Code::kNotFound, std::string(kind) + " '" + std::string(key) + "' not found");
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

Status CheckNamespace(std::string_view space) { return CheckName("namespace", space); }

Status CheckKeep(int keep) {
  if (keep >= 1) return Status::Ok();
  return Status(Code::kInvalidArgument,
                "keep: at least one version must be kept, got " + std::to_string(keep));
}

Status CheckVersion(int64_t version) {
  if (version >= 0) return Status::Ok();
  return Status(Code::kInvalidArgument,
                "version: must be 0 (newest) or positive, got " + std::to_string(version));
}

Status CheckSchemaVersion(int64_t current, int64_t newest) {
  if (current <= newest) return Status::Ok();
  return Status(Code::kFailedPrecondition, "database schema version " + std::to_string(current) +
                                               " is newer than this build supports (" +
                                               std::to_string(newest) + "); upgrade Sightline");
}

Status MigrationFailed(int version, const Status& applied) {
  return Status(applied.code(),
                "schema migration " + std::to_string(version) + ": " + applied.message());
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

StatusOr<v1::Demonstration> RetriedDemonstration(v1::Demonstration existing,
                                                 const v1::Demonstration& upload) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::vector<std::string> conflicts,
                             IdempotencyConflicts(existing, upload));
  if (conflicts.empty()) return existing;
  std::string fields;
  for (const std::string& field : conflicts) fields += (fields.empty() ? "" : ", ") + field;
  return Status(Code::kAlreadyExists, "idempotency_key '" + upload.idempotency_key() +
                                          "' was used for demonstration " + existing.id() +
                                          " with other content (differs in " + fields + ")");
}

StatusOr<DemonstrationBlobs> DemonstrationBlobsOf(const v1::Demonstration& demo) {
  DemonstrationBlobs blobs;
  SIGHTLINE_ASSIGN_OR_RETURN(blobs.object_types, ObjectTypesBytes(demo));
  v1::SnapshotBatch batch;
  *batch.mutable_snapshots() = demo.snapshots();
  SIGHTLINE_ASSIGN_OR_RETURN(blobs.snapshots, DeterministicBytes(batch));
  return blobs;
}

StatusOr<EnvironmentBlobs> EnvironmentBlobsOf(const v1::Environment& environment) {
  EnvironmentBlobs blobs;
  SIGHTLINE_ASSIGN_OR_RETURN(blobs.map, DeterministicBytes(environment.map()));
  v1::OccupancyMap header = environment.map();
  header.clear_cells();
  SIGHTLINE_ASSIGN_OR_RETURN(blobs.header, DeterministicBytes(header));
  return blobs;
}

StatusOr<DemonstrationToInsert> PrepareDemonstration(const v1::Demonstration& upload) {
  DemonstrationToInsert out;
  SIGHTLINE_ASSIGN_OR_RETURN(DemonstrationBlobs blobs, DemonstrationBlobsOf(upload));
  out.snapshots = std::move(blobs.snapshots);
  out.object_types = std::move(blobs.object_types);
  v1::Demonstration& demo = out.demo;
  *demo.mutable_object_types() = upload.object_types();
  demo.set_category(upload.category());
  demo.set_source(upload.source());
  demo.set_idempotency_key(upload.idempotency_key());
  demo.set_snapshot_count(upload.snapshots_size());
  demo.set_object_count(CountObjects(upload));
  SIGHTLINE_ASSIGN_OR_RETURN(*demo.mutable_sha256(), Sha256Hex(out.snapshots));
  SIGHTLINE_ASSIGN_OR_RETURN(*demo.mutable_id(), NewId("demo-"));
  return out;
}

Status DemonstrationNotFound(std::string_view id) { return NotFound("demonstration", id); }

StatusOr<v1::Demonstration> DemonstrationWithObjectTypes(std::string_view space,
                                                         std::string_view id,
                                                         const std::string& object_types) {
  v1::Demonstration demo;
  // The bytes are a Demonstration holding only object_types.
  if (!demo.ParseFromString(object_types)) {
    return DemonstrationDataLoss(id, "unreadable object types");
  }
  demo.set_id(std::string(id));
  demo.set_namespace_(std::string(space));
  return demo;
}

Status AttachSnapshots(v1::Demonstration& demo, const std::string& snapshots) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string sha256, Sha256Hex(snapshots));
  if (sha256 != demo.sha256()) {
    return DemonstrationDataLoss(demo.id(), "snapshots failed their checksum");
  }
  v1::SnapshotBatch batch;
  if (!batch.ParseFromString(snapshots)) {
    return DemonstrationDataLoss(demo.id(), "unreadable snapshots");
  }
  demo.mutable_snapshots()->Swap(batch.mutable_snapshots());
  return Status::Ok();
}

StatusOr<std::string> ModelChecksumBytes(const v1::SceneModel& model) {
  if (model.sha256().empty() && !model.has_created_at() && model.namespace_().empty()) {
    return DeterministicBytes(model);
  }
  v1::SceneModel cleared = model;  // models are large: copy only when needed
  cleared.clear_sha256();
  cleared.clear_created_at();
  cleared.clear_namespace_();
  return DeterministicBytes(cleared);
}

void ClearRelationPoses(v1::SceneModel& model) {
  for (v1::Ism& ism : *model.mutable_isms()) {
    for (v1::IsmMember& member : *ism.mutable_members()) {
      member.clear_relations();
    }
  }
}

StatusOr<std::string> PrepareModel(v1::SceneModel& model, std::string_view space, int64_t version,
                                   int64_t now_us) {
  model.set_version(version);
  model.clear_sha256();  // cleared first, so ModelChecksumBytes need not copy
  model.clear_created_at();
  model.clear_namespace_();
  SIGHTLINE_ASSIGN_OR_RETURN(std::string bytes, ModelChecksumBytes(model));
  SIGHTLINE_ASSIGN_OR_RETURN(*model.mutable_sha256(), Sha256Hex(bytes));
  *model.mutable_created_at() = MicrosToTimestamp(now_us);
  model.set_namespace_(std::string(space));
  return bytes;
}

v1::SceneModel ListedModel(std::string_view space, std::string_view name, int64_t version,
                           int64_t created_at_us, std::string_view sha256,
                           const std::string& bytes) {
  auto model = VerifyModel(space, name, version, created_at_us, sha256, bytes, false);
  if (model.ok()) return *std::move(model);
  v1::SceneModel damaged;
  damaged.set_name(std::string(name));
  damaged.set_version(version);
  *damaged.mutable_created_at() = MicrosToTimestamp(created_at_us);
  damaged.set_namespace_(std::string(space));
  damaged.set_damage(std::string(model.status().message()));
  return damaged;
}

StatusOr<v1::SceneModel> VerifyModel(std::string_view space, std::string_view name, int64_t version,
                                     int64_t created_at_us, std::string_view sha256,
                                     const std::string& bytes, bool full) {
  SIGHTLINE_ASSIGN_OR_RETURN(std::string actual, Sha256Hex(bytes));
  if (actual != sha256) {
    return Status(Code::kDataLoss, Describe("model", name, version) + " failed its checksum");
  }
  v1::SceneModel model;
  if (!model.ParseFromString(bytes) || model.name() != name || model.version() != version) {
    return Status(Code::kDataLoss,
                  Describe("model", name, version) + ": stored bytes are not this model");
  }
  model.set_sha256(std::move(actual));
  *model.mutable_created_at() = MicrosToTimestamp(created_at_us);
  model.set_namespace_(std::string(space));
  if (!full) ClearRelationPoses(model);
  return model;
}

Status ModelNotFound(std::string_view name, int64_t version) {
  return VersionNotFound("model", name, version);
}

StatusOr<EnvironmentToInsert> PrepareEnvironment(const v1::Environment& environment) {
  SIGHTLINE_RETURN_IF_ERROR(CheckName("environment.name", environment.name()));
  EnvironmentToInsert out;
  SIGHTLINE_ASSIGN_OR_RETURN(EnvironmentBlobs blobs, EnvironmentBlobsOf(environment));
  out.map = std::move(blobs.map);
  out.header = std::move(blobs.header);
  v1::Environment& stored = out.environment;
  stored.set_name(environment.name());
  *stored.mutable_map() = environment.map();
  stored.mutable_map()->clear_cells();
  SIGHTLINE_ASSIGN_OR_RETURN(*stored.mutable_sha256(), Sha256Hex(out.map));
  return out;
}

StatusOr<v1::Environment> EnvironmentWithoutCells(std::string_view space, std::string_view name,
                                                  int64_t version, int64_t created_at_us,
                                                  std::string_view sha256,
                                                  const std::string& header) {
  v1::Environment environment;
  environment.set_namespace_(std::string(space));
  environment.set_name(std::string(name));
  environment.set_version(version);
  if (!environment.mutable_map()->ParseFromString(header)) {
    return Status(Code::kDataLoss,
                  Describe("environment", name, version) + ": unreadable map header");
  }
  *environment.mutable_created_at() = MicrosToTimestamp(created_at_us);
  environment.set_sha256(std::string(sha256));
  return environment;
}

Status AttachCells(v1::Environment& environment, const std::string& map) {
  SIGHTLINE_ASSIGN_OR_RETURN(const std::string sha256, Sha256Hex(map));
  const std::string described = Describe("environment", environment.name(), environment.version());
  if (sha256 != environment.sha256()) {
    return Status(Code::kDataLoss, described + ": map failed its checksum");
  }
  if (!environment.mutable_map()->ParseFromString(map)) {
    return Status(Code::kDataLoss, described + ": unreadable map");
  }
  return Status::Ok();
}

Status EnvironmentNotFound(std::string_view name, int64_t version) {
  return VersionNotFound("environment", name, version);
}

}  // namespace sightline::storage
