// `upload FILE.json` and `import-asr FILE.sqlite`.

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "clients/sightline/commands.h"
#include "clients/sightline/demonstration_listing.h"
#include "clients/sightline/print.h"
#include "clients/sightline/session.h"
#include "clients/sightline/upload.h"
#include "formats/asr_recording.h"
#include "sightline/v1/demonstration.grpc.pb.h"
#include "storage/records.h"

namespace sightline::cli {
namespace {

class Sha256 {
 public:
  Sha256() : context_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!context_ || EVP_DigestInit_ex(context_.get(), EVP_sha256(), nullptr) != 1) {
      throw std::runtime_error("OpenSSL SHA-256 unavailable");
    }
  }
  void Update(std::string_view bytes) {
    EVP_DigestUpdate(context_.get(), bytes.data(), bytes.size());
  }
  std::string HexDigest() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int size = 0;
    EVP_DigestFinal_ex(context_.get(), digest, &size);
    static constexpr char kHex[] = "0123456789abcdef";
    std::string hex;
    for (unsigned int i = 0; i < size; ++i) {
      hex += kHex[digest[i] >> 4];
      hex += kHex[digest[i] & 0xf];
    }
    return hex;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context_;
};

std::string DeterministicBytes(const google::protobuf::Message& message) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    message.SerializeToCodedStream(&coded);
  }
  return bytes;
}

// Fixed-width little-endian length, so that no two sequences of parts hash
// the same bytes.
void UpdateWithLength(Sha256& hash, std::string_view bytes) {
  std::uint64_t size = bytes.size();
  char prefix[8];
  for (char& byte : prefix) {
    byte = static_cast<char>(size & 0xff);
    size >>= 8;
  }
  hash.Update(std::string_view(prefix, sizeof prefix));
  hash.Update(bytes);
}

std::vector<formats::DemonstrationUpload> WithFileErrors(
    const std::string& path,
    const std::function<std::vector<formats::DemonstrationUpload>()>& parse) {
  try {
    return parse();
  } catch (const formats::FormatError& e) {
    // The JSON parsers name the JSON path, the recording importer the file.
    const std::string message = e.what();
    throw InputError(message.starts_with(path) ? message : path + ": " + message);
  }
}

// Deletes the demonstrations an upload that failed part-way had stored, so
// that it stores nothing; says what it did, to follow the error.
std::string RemoveUploaded(Session& session, const std::vector<std::string>& ids) {
  if (ids.empty()) return "; nothing uploaded";
  auto stub = v1::DemonstrationService::NewStub(session.Channel());
  std::string kept;
  for (auto id = ids.rbegin(); id != ids.rend(); ++id) {
    grpc::ClientContext context;
    session.SetDeadline(context);
    v1::DeleteDemonstrationRequest request;
    request.set_id(*id);
    v1::DeleteDemonstrationResponse response;
    if (const auto status = stub->DeleteDemonstration(&context, request, &response); !status.ok()) {
      kept += (kept.empty() ? "" : ", ") + *id + " (" + status.error_message() + ")";
    }
  }
  if (!kept.empty()) return "; could not remove what this upload stored: " + kept;
  return "; nothing uploaded (removed the " + std::to_string(ids.size()) +
         " demonstrations this upload had stored)";
}

struct UploadOptions {
  std::string file;
  std::string object_db;
  std::string idempotency_key;
};

void UploadAll(Session& session, const UploadOptions& options,
               std::vector<formats::DemonstrationUpload> scenes) {
  if (scenes.empty()) throw InputError(options.file + ": no demonstrations in the file");
  if (!options.object_db.empty()) {
    const std::string text = ReadInputFile(options.object_db);
    std::vector<v1::ObjectType> database;
    try {
      database = formats::ParseObjectDatabaseJson(text);
    } catch (const formats::FormatError& e) {
      throw InputError(options.object_db + ": " + e.what());
    }
    for (auto& scene : scenes) AddObjectTypesFromDatabase(database, &scene);
  }
  AssignIdempotencyKeys(options.idempotency_key, &scenes);

  const UploadPlan plan = PlanUpload(scenes, ListAllDemonstrations(session, ""));
  if (!plan.conflicts.empty()) {
    std::string lines;
    for (const std::string& conflict : plan.conflicts) lines += "\n  " + conflict;
    throw CommandError(kExitRejected, "ALREADY_EXISTS",
                       options.file + ": nothing uploaded:" + lines);
  }
  std::vector<v1::Demonstration> results;
  std::vector<std::string> created;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (plan.stored[i].has_value()) {
      results.push_back(*plan.stored[i]);
      if (!session.options.json) {
        std::cout << "already stored as " << FormatDemonstrationLine(results.back()) << std::flush;
      }
      continue;
    }
    try {
      results.push_back(UploadDemonstration(session, scenes[i]));
    } catch (const CommandError& e) {
      throw CommandError(e.exit_code(), e.code(),
                         std::string(e.what()) + RemoveUploaded(session, created));
    }
    created.push_back(results.back().id());
    if (!session.options.json) std::cout << FormatDemonstrationLine(results.back()) << std::flush;
  }
  if (session.options.json) {
    std::vector<const google::protobuf::Message*> messages;
    for (const auto& demonstration : results) messages.push_back(&demonstration);
    std::cout << ToJsonList("demonstrations", messages);
  }
}

void AddSharedUploadOptions(CLI::App* command, UploadOptions& options) {
  command->add_option("--object-db", options.object_db,
                      "object database JSON giving the symmetry of types the file does not list");
  command->add_option("--idempotency-key", options.idempotency_key,
                      "key instead of the default SHA-256 of category and snapshots (files of one "
                      "category only)");
}

}  // namespace

std::string DefaultIdempotencyKey(const formats::DemonstrationUpload& scene) {
  Sha256 hash;
  UpdateWithLength(hash, scene.header.category());
  for (const v1::Snapshot& snapshot : scene.snapshots)
    UpdateWithLength(hash, DeterministicBytes(snapshot));
  return hash.HexDigest();
}

void AddObjectTypesFromDatabase(const std::vector<v1::ObjectType>& database,
                                formats::DemonstrationUpload* scene) {
  std::set<std::string> listed;
  for (const auto& type : scene->header.object_types()) listed.insert(type.type());
  std::set<std::string> occurring;
  for (const auto& snapshot : scene->snapshots) {
    for (const auto& object : snapshot.objects()) occurring.insert(object.type());
  }
  for (const v1::ObjectType& entry : database) {
    if (occurring.contains(entry.type()) && listed.insert(entry.type()).second) {
      *scene->header.add_object_types() = entry;
    }
  }
}

void AssignIdempotencyKeys(const std::string& key_override,
                           std::vector<formats::DemonstrationUpload>* scenes) {
  if (!key_override.empty()) {
    if (scenes->size() != 1) {
      throw CommandError(kExitUsage, "INVALID_INPUT",
                         "--idempotency-key needs a file of one category; this one has " +
                             std::to_string(scenes->size()));
    }
    scenes->front().header.set_idempotency_key(key_override);
    return;
  }
  for (auto& scene : *scenes) {
    if (scene.header.idempotency_key().empty()) {
      scene.header.set_idempotency_key(DefaultIdempotencyKey(scene));
    }
  }
}

UploadPlan PlanUpload(const std::vector<formats::DemonstrationUpload>& scenes,
                      const std::vector<v1::Demonstration>& stored) {
  std::map<std::string, const v1::Demonstration*> by_key;
  for (const v1::Demonstration& demonstration : stored) {
    if (!demonstration.idempotency_key().empty()) {
      by_key.emplace(demonstration.idempotency_key(), &demonstration);
    }
  }
  UploadPlan plan;
  for (const formats::DemonstrationUpload& scene : scenes) {
    std::optional<v1::Demonstration>& same = plan.stored.emplace_back();
    const auto found = by_key.find(scene.header.idempotency_key());
    if (found == by_key.end()) continue;
    // Compared as the server compares a retry, with the same checksum.
    v1::Demonstration upload;
    upload.set_category(scene.header.category());
    upload.set_source(found->second->source());
    *upload.mutable_object_types() = scene.header.object_types();
    for (const v1::Snapshot& snapshot : scene.snapshots) *upload.add_snapshots() = snapshot;
    auto blobs = storage::DemonstrationBlobsOf(upload);
    auto sha256 = blobs.ok() ? storage::Sha256Hex(blobs->snapshots) : blobs.status();
    if (!sha256.ok()) throw CommandError(kExitServerError, "INTERNAL", sha256.status().message());
    upload.set_sha256(*sha256);
    const auto conflicts = storage::IdempotencyConflicts(*found->second, upload);
    if (conflicts.ok() && conflicts->empty()) {
      same = *found->second;
      continue;
    }
    std::string fields;
    for (const std::string& field : conflicts.ok() ? *conflicts : std::vector<std::string>{}) {
      fields += (fields.empty() ? "" : ", ") + field;
    }
    plan.conflicts.push_back("category " + scene.header.category() + ": idempotency_key '" +
                             scene.header.idempotency_key() + "' names " + found->second->id() +
                             ", which differs in " + (fields.empty() ? "content" : fields));
  }
  return plan;
}

std::vector<v1::UploadDemonstrationRequest> UploadMessages(
    const formats::DemonstrationUpload& scene) {
  std::vector<v1::UploadDemonstrationRequest> messages(1);
  *messages.front().mutable_header() = scene.header;
  for (std::size_t begin = 0; begin < scene.snapshots.size(); begin += kSnapshotsPerBatch) {
    const std::size_t end = std::min(scene.snapshots.size(), begin + kSnapshotsPerBatch);
    auto* batch = messages.emplace_back().mutable_batch();
    for (std::size_t i = begin; i < end; ++i) *batch->add_snapshots() = scene.snapshots[i];
  }
  return messages;
}

v1::Demonstration UploadDemonstration(Session& session, const formats::DemonstrationUpload& scene) {
  auto stub = v1::DemonstrationService::NewStub(session.Channel());
  grpc::ClientContext context;
  session.SetDeadline(context);
  v1::Demonstration demonstration;
  auto writer = stub->UploadDemonstration(&context, &demonstration);
  for (const auto& message : UploadMessages(scene)) {
    // A failed write means the stream is broken; Finish says why.
    if (!writer->Write(message)) break;
  }
  writer->WritesDone();
  const grpc::Status status = writer->Finish();
  if (!status.ok()) throw RpcError(status);
  return demonstration;
}

void AddUploadCommands(CLI::App& app, Session& session) {
  auto upload = std::make_shared<UploadOptions>();
  auto* upload_command = app.add_subcommand(
      "upload", "Upload the demonstrations of a JSON file, one per scene category");
  upload_command->add_option("FILE", upload->file, "demonstration JSON file (docs/formats.md)")
      ->required();
  AddSharedUploadOptions(upload_command, *upload);
  upload_command->callback([&session, upload] {
    session.command = "upload";
    session.action = [&session, upload] {
      const std::string text = ReadInputFile(upload->file);
      UploadAll(session, *upload, WithFileErrors(upload->file, [&] {
                  return formats::ParseDemonstrationJson(text);
                }));
    };
  });

  auto import = std::make_shared<UploadOptions>();
  auto* import_command = app.add_subcommand(
      "import-asr", "Upload the recorded patterns of an asr-ros SQLite recording");
  import_command->add_option("FILE", import->file, "asr-ros recording (.sqlite)")->required();
  AddSharedUploadOptions(import_command, *import);
  import_command->callback([&session, import] {
    session.command = "import-asr";
    session.action = [&session, import] {
      UploadAll(session, *import, WithFileErrors(import->file, [&] {
                  return formats::ImportAsrRecording(import->file);
                }));
    };
  });
}

}  // namespace sightline::cli
