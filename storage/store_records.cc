#include "storage/store_records.h"

#include <string>

#include "storage/model_rules.h"
#include "storage/model_store.h"
#include "storage/records.h"
#include "storage/status_macros.h"

namespace sightline::storage {
namespace {

Status Bad(int64_t index, const std::string& what, Code code, const std::string& problem) {
  return Status(code, "record " + std::to_string(index) + " (" + what + "): " + problem);
}

std::string Versioned(const std::string& kind, const std::string& name, int64_t version) {
  return kind + " '" + name + "' version " + std::to_string(version);
}

}  // namespace

std::string ImportedNamespace(std::string_view recorded) {
  return std::string(recorded.empty() ? kDefaultNamespace : recorded);
}

StatusOr<std::string> SearchBodyOf(const v1::SearchSession& session) {
  return DeterministicBytes(session);
}

Status CheckImportRecord(const v1::StoreRecord& record, int64_t index) {
  switch (record.record_case()) {
    case v1::StoreRecord::kDemonstration: {
      const v1::Demonstration& demo = record.demonstration();
      const std::string what = "demonstration '" + demo.id() + "'";
      if (demo.id().empty()) return Bad(index, what, Code::kInvalidArgument, "id: required");
      if (demo.category().empty())
        return Bad(index, what, Code::kInvalidArgument, "category: required");
      SIGHTLINE_ASSIGN_OR_RETURN(const DemonstrationBlobs blobs, DemonstrationBlobsOf(demo));
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string sha256, Sha256Hex(blobs.snapshots));
      if (sha256 != demo.sha256())
        return Bad(index, what, Code::kDataLoss, "snapshots do not match their sha256");
      if (demo.snapshot_count() != demo.snapshots_size() ||
          demo.object_count() != CountObjects(demo))
        return Bad(index, what, Code::kDataLoss,
                   "snapshot_count or object_count disagree with the snapshots");
      return Status::Ok();
    }
    case v1::StoreRecord::kModel: {
      const v1::SceneModel& model = record.model();
      const std::string what = Versioned("model", model.name(), model.version());
      if (Status name = CheckName("model.name", model.name()); !name.ok())
        return Bad(index, what, name.code(), name.message());
      if (model.version() <= 0)
        return Bad(index, what, Code::kInvalidArgument, "version: must be positive");
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string bytes, ModelChecksumBytes(model));
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string sha256, Sha256Hex(bytes));
      if (sha256 != model.sha256())
        return Bad(index, what, Code::kDataLoss, "content does not match its sha256");
      if (Status content = CheckModelContent(model); !content.ok())
        return Bad(index, what, content.code(), content.message());
      return Status::Ok();
    }
    case v1::StoreRecord::kModelCounter:
    case v1::StoreRecord::kEnvironmentCounter: {
      const v1::VersionCounter& counter =
          record.has_model_counter() ? record.model_counter() : record.environment_counter();
      const std::string what = "version counter '" + counter.name() + "'";
      if (Status name = CheckName("name", counter.name()); !name.ok())
        return Bad(index, what, name.code(), name.message());
      if (counter.last_version() <= 0)
        return Bad(index, what, Code::kInvalidArgument, "last_version: must be positive");
      return Status::Ok();
    }
    case v1::StoreRecord::kJob: {
      const v1::JobRecord& job = record.job();
      const std::string what = "job '" + job.job().id() + "'";
      if (job.job().id().empty()) return Bad(index, what, Code::kInvalidArgument, "id: required");
      if (job.job().state() == v1::JOB_STATE_UNSPECIFIED ||
          !v1::JobState_IsValid(job.job().state()))
        return Bad(index, what, Code::kInvalidArgument, "state: unknown");
      if ((job.job().state() == v1::JOB_STATE_RUNNING) != !job.worker().empty())
        return Bad(index, what, Code::kInvalidArgument,
                   "worker: must be set exactly when the job is RUNNING");
      return Status::Ok();
    }
    case v1::StoreRecord::kEnvironment: {
      const v1::Environment& environment = record.environment();
      const std::string what = Versioned("environment", environment.name(), environment.version());
      if (Status name = CheckName("environment.name", environment.name()); !name.ok())
        return Bad(index, what, name.code(), name.message());
      if (environment.version() <= 0)
        return Bad(index, what, Code::kInvalidArgument, "version: must be positive");
      SIGHTLINE_ASSIGN_OR_RETURN(const EnvironmentBlobs blobs, EnvironmentBlobsOf(environment));
      SIGHTLINE_ASSIGN_OR_RETURN(const std::string sha256, Sha256Hex(blobs.map));
      if (sha256 != environment.sha256())
        return Bad(index, what, Code::kDataLoss, "map does not match its sha256");
      return Status::Ok();
    }
    case v1::StoreRecord::kSearch: {
      const v1::SearchSession& session = record.search();
      const std::string what = "search session '" + session.id() + "'";
      if (session.id().empty()) return Bad(index, what, Code::kInvalidArgument, "id: required");
      if (session.revision() <= 0)
        return Bad(index, what, Code::kInvalidArgument, "revision: must be positive");
      if (session.state() == v1::SEARCH_STATE_UNSPECIFIED ||
          !v1::SearchState_IsValid(session.state()))
        return Bad(index, what, Code::kInvalidArgument, "state: unknown");
      return Status::Ok();
    }
    case v1::StoreRecord::kToken: {
      const v1::StoredToken& token = record.token();
      const std::string what = "token '" + token.token().id() + "'";
      if (token.token().id().empty())
        return Bad(index, what, Code::kInvalidArgument, "id: required");
      if (token.token().role() == v1::ROLE_UNSPECIFIED || !v1::Role_IsValid(token.token().role()))
        return Bad(index, what, Code::kInvalidArgument, "role: unknown");
      if (token.salt().empty() || token.key_sha256().size() != 32)
        return Bad(index, what, Code::kDataLoss, "salt or key_sha256 missing");
      if (token.token().revoked() != token.token().has_revoked_at())
        return Bad(index, what, Code::kInvalidArgument,
                   "revoked_at: must be set exactly when the token is revoked");
      return Status::Ok();
    }
    case v1::StoreRecord::kHeader:
    case v1::StoreRecord::kTrailer:
    case v1::StoreRecord::RECORD_NOT_SET:
      break;
  }
  return Bad(index, "no data", Code::kInvalidArgument,
             "expected a demonstration, model, counter, job, environment, search session or "
             "token");
}

}  // namespace sightline::storage
