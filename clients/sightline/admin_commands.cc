// sightline admin migrate | check | export | import: commands on the store itself,
// not on a server (docs/operations.md). An export is a file of delimited
// StoreRecord messages (sightline/v1/store_export.proto) between a header
// and a trailer; an import goes into an empty store in one transaction.

#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <google/protobuf/util/message_differencer.h>
#include <google/protobuf/util/time_util.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "clients/sightline/commands.h"
#include "requests/grpc_status.h"
#include "storage/model_store.h"
#include "storage/store_check.h"

namespace sightline::cli {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::TimeUtil;
using Record = v1::StoreRecord;

constexpr int kFormat = 1;

struct AdminOptions {
  std::string store;  // from --store, else SIGHTLINE_STORE
  std::string file;
};

CommandError StoreError(const storage::Status& status) {
  return RpcError(requests::ToGrpc(status));
}

std::unique_ptr<storage::ModelStore> OpenStore(const AdminOptions& options) {
  std::string url = options.store;
  if (url.empty()) {
    if (const char* env = std::getenv("SIGHTLINE_STORE"); env != nullptr) url = env;
  }
  if (url.empty()) {
    throw CommandError(kExitUsage, "INVALID_ARGUMENT",
                       "--store: required (or set SIGHTLINE_STORE), e.g. "
                       "sqlite:///var/lib/sightline/sightline.db or postgresql://host/db");
  }
  auto store = storage::OpenModelStore(url);
  if (!store.ok()) throw StoreError(store.status());
  return std::move(*store);
}

std::string SourceOf(const AdminOptions& options) {
  if (!options.store.empty()) return storage::RedactedStoreUrl(options.store);
  const char* env = std::getenv("SIGHTLINE_STORE");
  return storage::RedactedStoreUrl(env != nullptr ? env : "");
}

// Counts per kind, as the trailer holds them.
void Count(const Record& record, v1::StoreExportTrailer& counts) {
  switch (record.record_case()) {
    case Record::kDemonstration:
      counts.set_demonstrations(counts.demonstrations() + 1);
      break;
    case Record::kModel:
      counts.set_models(counts.models() + 1);
      break;
    case Record::kModelCounter:
      counts.set_model_counters(counts.model_counters() + 1);
      break;
    case Record::kJob:
      counts.set_jobs(counts.jobs() + 1);
      break;
    case Record::kEnvironment:
      counts.set_environments(counts.environments() + 1);
      break;
    case Record::kEnvironmentCounter:
      counts.set_environment_counters(counts.environment_counters() + 1);
      break;
    case Record::kSearch:
      counts.set_searches(counts.searches() + 1);
      break;
    case Record::kToken:
      counts.set_tokens(counts.tokens() + 1);
      break;
    default:
      break;
  }
}

std::string Summary(const v1::StoreExportTrailer& counts) {
  return std::to_string(counts.demonstrations()) + " demonstrations, " +
         std::to_string(counts.models()) + " model versions, " + std::to_string(counts.jobs()) +
         " jobs, " + std::to_string(counts.environments()) + " environment versions, " +
         std::to_string(counts.searches()) + " search sessions, " +
         std::to_string(counts.tokens()) + " tokens";
}

void Migrate(Session&, const AdminOptions& options) {
  OpenStore(options);  // opening migrates
  std::cout << "store " << SourceOf(options) << ": schema is current\n";
}

void Check(Session&, const AdminOptions& options) {
  std::unique_ptr<storage::ModelStore> store = OpenStore(options);
  v1::StoreExportTrailer counts;
  const storage::Status status =
      storage::CheckStore(*store, [&](const Record& record) { Count(record, counts); });
  if (!status.ok()) throw StoreError(status);
  std::cout << "store " << SourceOf(options) << " is consistent: " << Summary(counts) << "\n";
}

void Export(Session&, const AdminOptions& options) {
  std::unique_ptr<storage::ModelStore> store = OpenStore(options);
  // Written beside the target and renamed at the end: a failed export never
  // leaves a file that looks whole.
  const fs::path target(options.file);
  const fs::path partial = target.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(options.file + ": cannot write: " + std::strerror(errno));
    google::protobuf::io::OstreamOutputStream stream(&out);
    auto write = [&](const Record& record) {
      if (!google::protobuf::util::SerializeDelimitedToZeroCopyStream(record, &stream)) {
        return storage::Status(storage::Code::kUnavailable, options.file + ": write failed");
      }
      return storage::Status::Ok();
    };
    Record header;
    header.mutable_header()->set_format(kFormat);
    *header.mutable_header()->mutable_exported_at() = TimeUtil::GetCurrentTime();
    header.mutable_header()->set_source(SourceOf(options));
    storage::Status status = write(header);
    Record trailer;
    if (status.ok()) {
      status = store->ExportRecords([&](const Record& record) {
        Count(record, *trailer.mutable_trailer());
        return write(record);
      });
    }
    if (status.ok()) status = write(trailer);
    if (!status.ok()) {
      fs::remove(partial);
      throw StoreError(status);
    }
    std::cout << "exported " << Summary(trailer.trailer()) << " to " << options.file << "\n";
  }
  fs::rename(partial, target);
}

void Import(Session&, const AdminOptions& options) {
  std::ifstream in(options.file, std::ios::binary);
  if (!in) throw InputError(options.file + ": cannot read: " + std::strerror(errno));
  google::protobuf::io::IstreamInputStream stream(&in);
  auto read = [&](Record& record) {
    bool clean_eof = false;
    const bool ok =
        google::protobuf::util::ParseDelimitedFromZeroCopyStream(&record, &stream, &clean_eof);
    return ok ? 1 : (clean_eof ? 0 : -1);
  };
  Record header;
  if (read(header) != 1 || !header.has_header()) {
    throw InputError(options.file + ": not a sightline store export (no header record)");
  }
  if (header.header().format() != kFormat) {
    throw InputError(options.file + ": export format " + std::to_string(header.header().format()) +
                     " is not supported (this build reads " + std::to_string(kFormat) + ")");
  }
  std::unique_ptr<storage::ModelStore> store = OpenStore(options);
  v1::StoreExportTrailer counts;
  int64_t index = 1;
  const storage::Status status =
      store->ImportRecords([&]() -> storage::StatusOr<std::optional<Record>> {
        Record record;
        ++index;
        const int got = read(record);
        if (got == 0) {
          return storage::Status(storage::Code::kDataLoss, options.file + ": ends after record " +
                                                               std::to_string(index - 1) +
                                                               " without its trailer (cut off?)");
        }
        if (got < 0) {
          return storage::Status(
              storage::Code::kDataLoss,
              options.file + ": record " + std::to_string(index) + " is unreadable");
        }
        if (!record.has_trailer()) {
          Count(record, counts);
          return std::optional<Record>(std::move(record));
        }
        if (!google::protobuf::util::MessageDifferencer::Equals(record.trailer(), counts)) {
          return storage::Status(storage::Code::kDataLoss, options.file + ": the trailer counts " +
                                                               Summary(record.trailer()) +
                                                               " but the file holds " +
                                                               Summary(counts));
        }
        Record after;
        if (read(after) != 0) {
          return storage::Status(
              storage::Code::kDataLoss,
              options.file + ": data after the trailer (record " + std::to_string(index + 1) + ")");
        }
        return std::optional<Record>();
      });
  if (!status.ok()) throw StoreError(status);
  std::cout << "imported " << Summary(counts) << " into " << SourceOf(options) << "\n";
}

CLI::App* AddAdmin(CLI::App& admin, Session& session, const std::string& name,
                   const std::string& description, std::shared_ptr<AdminOptions> options,
                   void (*run)(Session&, const AdminOptions&)) {
  auto* command = admin.add_subcommand(name, description);
  command->add_option("--store", options->store,
                      "store URL: sqlite:///path.db or postgresql://... (env SIGHTLINE_STORE)");
  command->callback([&session, name, options, run] {
    session.command = "admin " + name;
    session.action = [&session, options, run] { run(session, *options); };
  });
  return command;
}

}  // namespace

void AddAdminCommands(CLI::App& app, Session& session) {
  auto options = std::make_shared<AdminOptions>();
  auto* admin = app.add_subcommand(
      "admin",
      "Commands on a store itself, run where the store is reachable (no server needed); tokens");
  admin->require_subcommand(1);
  AddAdmin(*admin, session, "migrate", "Bring a store's schema to this build's version", options,
           Migrate);
  AddAdmin(*admin, session, "check",
           "Check that a store is whole: the backend's own check, then every record's checksum "
           "and fields and the version counters",
           options, Check);
  AddAdmin(*admin, session, "export", "Write every record of a store to a file", options, Export)
      ->add_option("--out", options->file, "export file to write")
      ->required();
  AddAdmin(*admin, session, "import", "Read an export into an empty store, all or nothing", options,
           Import)
      ->add_option("--in", options->file, "export file to read")
      ->required()
      ->check(CLI::ExistingFile);
  AddTokenCommands(*admin, session);
}

}  // namespace sightline::cli
