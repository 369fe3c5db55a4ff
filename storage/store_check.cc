#include "storage/store_check.h"

#include <cstdint>
#include <map>
#include <string>

#include "storage/status_macros.h"
#include "storage/store_records.h"

namespace sightline::storage {
namespace {

// The newest version stored per name, and the counters, of one kind.
struct Versions {
  std::map<std::string, int64_t> newest;
  std::map<std::string, int64_t> counters;

  Status Check(const std::string& kind) const {
    for (const auto& [name, version] : newest) {
      const auto counter = counters.find(name);
      if (counter == counters.end()) {
        return Status(Code::kDataLoss, kind + " " + name + ": version " + std::to_string(version) +
                                           " is stored but the name has no version counter");
      }
      if (counter->second < version) {
        return Status(Code::kDataLoss, kind + " " + name + ": version " + std::to_string(version) +
                                           " is stored but the counter is at " +
                                           std::to_string(counter->second));
      }
    }
    return Status::Ok();
  }
};

void Note(std::map<std::string, int64_t>& newest, const std::string& name, int64_t version) {
  int64_t& known = newest[name];
  if (version > known) known = version;
}

}  // namespace

Status CheckStore(ModelStore& store, const std::function<void(const v1::StoreRecord&)>& seen) {
  SIGHTLINE_RETURN_IF_ERROR(store.CheckIntegrity());
  Versions models;
  Versions environments;
  int64_t index = 1;  // the header's, in an export file
  SIGHTLINE_RETURN_IF_ERROR(store.ExportRecords([&](const v1::StoreRecord& record) {
    // Any record an import would refuse is damage here.
    if (Status status = CheckImportRecord(record, ++index); !status.ok()) {
      return Status(Code::kDataLoss, status.message());
    }
    switch (record.record_case()) {
      case v1::StoreRecord::kModel:
        Note(models.newest, record.model().name(), record.model().version());
        break;
      case v1::StoreRecord::kModelCounter:
        models.counters[record.model_counter().name()] = record.model_counter().last_version();
        break;
      case v1::StoreRecord::kEnvironment:
        Note(environments.newest, record.environment().name(), record.environment().version());
        break;
      case v1::StoreRecord::kEnvironmentCounter:
        environments.counters[record.environment_counter().name()] =
            record.environment_counter().last_version();
        break;
      default:
        break;
    }
    seen(record);
    return Status::Ok();
  }));
  SIGHTLINE_RETURN_IF_ERROR(models.Check("model"));
  return environments.Check("environment");
}

}  // namespace sightline::storage
