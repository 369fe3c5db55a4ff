#pragma once
// The upload path shared by `upload` and `import-asr`: preparing the
// demonstrations of a file and streaming each to UploadDemonstration.

#include <optional>
#include <string>
#include <vector>

#include "formats/demonstration_file.h"
#include "sightline/v1/demonstration.pb.h"

namespace sightline::cli {

class Session;

// At most this many snapshots per SnapshotBatch message.
inline constexpr int kSnapshotsPerBatch = 64;

// Hex SHA-256 of the category and the deterministic serialization of the
// snapshots, so uploading the same demonstration again is a no-op.
std::string DefaultIdempotencyKey(const formats::DemonstrationUpload& scene);

// Adds to the header the database's entry for every object type that occurs
// in the snapshots and that the header does not list already: types from the
// file win over the database.
void AddObjectTypesFromDatabase(const std::vector<v1::ObjectType>& database,
                                formats::DemonstrationUpload* scene);

// Sets each scene's idempotency key: `key_override` if given (only for a
// file of one scene: one key cannot name two demonstrations), else the key
// the file gives, else DefaultIdempotencyKey. Throws CommandError (exit 2)
// for an override with several scenes.
void AssignIdempotencyKeys(const std::string& key_override,
                           std::vector<formats::DemonstrationUpload>* scenes);

// What uploading a file does with each of its scenes, decided from the
// namespace's stored demonstrations before anything is sent, so that an
// upload stores all of a file or nothing of it.
struct UploadPlan {
  // Per scene: the stored demonstration that holds its idempotency key with
  // the same category, object types and snapshots (the source may differ:
  // the same demonstrations in another file), or nullopt to upload it.
  std::vector<std::optional<v1::Demonstration>> stored;
  // One line for each scene whose key is stored with other content.
  std::vector<std::string> conflicts;
};
UploadPlan PlanUpload(const std::vector<formats::DemonstrationUpload>& scenes,
                      const std::vector<v1::Demonstration>& stored);

// The messages of one UploadDemonstration stream: the header, then batches of
// at most kSnapshotsPerBatch snapshots.
std::vector<v1::UploadDemonstrationRequest> UploadMessages(
    const formats::DemonstrationUpload& scene);

// Streams one demonstration; throws CommandError if the server rejects it.
v1::Demonstration UploadDemonstration(Session& session, const formats::DemonstrationUpload& scene);

}  // namespace sightline::cli
