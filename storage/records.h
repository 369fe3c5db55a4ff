#pragma once
// Rules every backend applies to the records it stores, kept in one place so
// that ids, checksums and views agree whichever database holds the data.

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "google/protobuf/message_lite.h"
#include "google/protobuf/timestamp.pb.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/search.pb.h"
#include "storage/status.h"

namespace sightline::storage {

// `prefix` + 2 * random_bytes hex digits from OpenSSL's CSPRNG, e.g.
// "demo-3f…". Eight bytes keep ids unique; an id that grants access by being
// known (a search session's) takes sixteen, so it cannot be guessed.
StatusOr<std::string> NewId(std::string_view prefix, int random_bytes = 8);

// The deterministic serialization of `message` (map order fixed), so equal
// messages give equal bytes and therefore equal checksums.
// INVALID_ARGUMENT if the message is too large to serialize.
StatusOr<std::string> DeterministicBytes(const google::protobuf::MessageLite& message);

// Lower-case hex SHA-256 of `bytes`; INTERNAL only if OpenSSL cannot run.
StatusOr<std::string> Sha256Hex(std::string_view bytes);

// NOT_FOUND "<kind> '<key>' not found": how a lookup of any record that
// finds nothing is reported.
Status NotFound(std::string_view kind, std::string_view key);

// The `Record` stored as `bytes` under `id`; DATA_LOSS "<kind> <id>:
// unreadable" if they do not parse.
template <typename Record>
StatusOr<Record> ParseRecord(std::string_view kind, std::string_view id, const std::string& bytes) {
  Record record;
  if (!record.ParseFromString(bytes)) {
    return Status(Code::kDataLoss, std::string(kind) + " " + std::string(id) + ": unreadable");
  }
  return record;
}

// Microseconds since the Unix epoch, now (wall clock: leases are compared
// across machines).
int64_t NowMicros();
int64_t ToMicros(std::chrono::system_clock::time_point time);
google::protobuf::Timestamp MicrosToTimestamp(int64_t micros);
int64_t TimestampToMicros(const google::protobuf::Timestamp& timestamp);

// The rules for a versioned record's key (models, environments): the name
// is required (the server checks its characters), the version is 0 (the
// newest, or every version) or positive. INVALID_ARGUMENT naming `field`
// or "version" otherwise.
Status CheckName(std::string_view field, std::string_view name);
Status CheckVersion(int64_t version);
// INVALID_ARGUMENT unless at least one version is to be kept.
Status CheckKeep(int keep);
// INVALID_ARGUMENT for an empty namespace.
Status CheckNamespace(std::string_view space);

// Schema migrations, as every backend runs them: FAILED_PRECONDITION if the
// database's schema version `current` is newer than this build's `newest`;
// a failed migration's error, naming its version.
Status CheckSchemaVersion(int64_t current, int64_t newest);
Status MigrationFailed(int version, const Status& applied);

// Distinct (type, id) pairs over all snapshots of `demo`.
int32_t CountObjects(const v1::Demonstration& demo);

// The bytes a demonstration's object_types are stored and compared as: the
// deterministic serialization of a Demonstration holding only them.
StatusOr<std::string> ObjectTypesBytes(const v1::Demonstration& demo);

// The idempotency rule. An upload whose idempotency key is already stored is
// a retry of the `stored` demonstration only if it repeats the whole upload:
// category, source, object_types (by ObjectTypesBytes, so equal messages in
// the same order) and snapshots (by sha256, the checksum of the canonical
// serialized snapshots, which both must have set). Returns the names of the
// differing fields in that order ("category", "source", "object_types",
// "snapshots"); empty for a retry.
StatusOr<std::vector<std::string>> IdempotencyConflicts(const v1::Demonstration& stored,
                                                        const v1::Demonstration& upload);

// `existing` holds the idempotency key `upload` came with: it is returned if
// the upload is a retry of it, else ALREADY_EXISTS naming the differing
// fields.
StatusOr<v1::Demonstration> RetriedDemonstration(v1::Demonstration existing,
                                                 const v1::Demonstration& upload);

// What PutDemonstration stores for `upload`, all but created_at: the
// demonstration it returns (a new id, the counts, sha256 of the snapshots,
// no snapshots) and the bytes of its object_types and snapshots columns.
// The blob columns of each kind: what Put and import store, so a store
// moved between backends keeps every byte.
struct DemonstrationBlobs {
  std::string object_types;  // ObjectTypesBytes
  std::string snapshots;     // a v1.SnapshotBatch
};
StatusOr<DemonstrationBlobs> DemonstrationBlobsOf(const v1::Demonstration& demo);

struct EnvironmentBlobs {
  std::string header;  // the map without cells
  std::string map;
};
StatusOr<EnvironmentBlobs> EnvironmentBlobsOf(const v1::Environment& environment);

struct DemonstrationToInsert {
  v1::Demonstration demo;
  std::string object_types;  // ObjectTypesBytes
  std::string snapshots;     // a v1.SnapshotBatch
};
StatusOr<DemonstrationToInsert> PrepareDemonstration(const v1::Demonstration& upload);

Status DemonstrationNotFound(std::string_view id);

// A demonstration `id` with the object_types stored as `object_types`; the
// caller fills in the other columns. DATA_LOSS if the bytes do not parse.
StatusOr<v1::Demonstration> DemonstrationWithObjectTypes(std::string_view space,
                                                         std::string_view id,
                                                         const std::string& object_types);

// Adds the snapshots stored as `snapshots` to `demo`, whose sha256 is the
// stored one; DATA_LOSS if they fail that checksum or do not parse.
Status AttachSnapshots(v1::Demonstration& demo, const std::string& snapshots);

// The bytes a model is stored as and checksummed over: its deterministic
// serialization with sha256, created_at and namespace cleared (name and version stay,
// so a row cannot pass for another version). SceneModel.sha256 is Sha256Hex
// of these bytes.
StatusOr<std::string> ModelChecksumBytes(const v1::SceneModel& model);

// Turns a full model into the BASIC view: every IsmMember.relations cleared,
// relation_count kept.
void ClearRelationPoses(v1::SceneModel& model);

// Stamps `model` as version `version` of namespace `space` written at
// `now_us` (sha256, created_at and namespace set) and returns the bytes to
// store: ModelChecksumBytes.
StatusOr<std::string> PrepareModel(v1::SceneModel& model, std::string_view space, int64_t version,
                                   int64_t now_us);

// The model a stored row holds, verified: `bytes` must hash to `sha256` and
// parse to the model `name` version `version` (DATA_LOSS otherwise). The
// BASIC view unless `full`.
StatusOr<v1::SceneModel> VerifyModel(std::string_view space, std::string_view name, int64_t version,
                                     int64_t created_at_us, std::string_view sha256,
                                     const std::string& bytes, bool full);

// The BASIC view of a stored row for a listing: VerifyModel's, or, when the
// row is damaged (DATA_LOSS), its name, version and creation time with
// `damage` saying why, so that one bad row does not hide every other model.
v1::SceneModel ListedModel(std::string_view space, std::string_view name, int64_t version,
                           int64_t created_at_us, std::string_view sha256,
                           const std::string& bytes);

// NOT_FOUND for `name` version `version`, or for the name at version 0.
Status ModelNotFound(std::string_view name, int64_t version);

// What PutEnvironment stores for `environment`, all but version and
// created_at: the environment it returns (sha256 of the serialized map, the
// map without cells) and the bytes of its header and map columns.
// INVALID_ARGUMENT if the name is empty.
struct EnvironmentToInsert {
  v1::Environment environment;
  std::string header;  // the map without cells
  std::string map;
};
StatusOr<EnvironmentToInsert> PrepareEnvironment(const v1::Environment& environment);

// An environment row without its cells: the map's header parsed from
// `header` (DATA_LOSS if it does not).
StatusOr<v1::Environment> EnvironmentWithoutCells(std::string_view space, std::string_view name,
                                                  int64_t version, int64_t created_at_us,
                                                  std::string_view sha256,
                                                  const std::string& header);

// Replaces the map of `environment`, whose sha256 is the stored one, by the
// whole map stored as `map`; DATA_LOSS if it fails that checksum or does
// not parse.
Status AttachCells(v1::Environment& environment, const std::string& map);

// NOT_FOUND for `name` version `version`, or for the name at version 0.
Status EnvironmentNotFound(std::string_view name, int64_t version);

}  // namespace sightline::storage
