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

// The bytes a model is stored as and checksummed over: its deterministic
// serialization with sha256 and created_at cleared (name and version stay,
// so a row cannot pass for another version). SceneModel.sha256 is Sha256Hex
// of these bytes.
StatusOr<std::string> ModelChecksumBytes(const v1::SceneModel& model);

// Turns a full model into the BASIC view: every IsmMember.relations cleared,
// relation_count kept.
void ClearRelationPoses(v1::SceneModel& model);

}  // namespace sightline::storage
