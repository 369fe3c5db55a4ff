#include "storage/store_check.h"

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "storage/status_macros.h"
#include "storage/store_records.h"

namespace sightline::storage {
namespace {

// A name within its namespace: versions are counted per namespace.
using Key = std::pair<std::string, std::string>;

// The newest version stored per name, and the counters, of one kind.
struct Versions {
  std::map<Key, int64_t> newest;
  std::map<Key, int64_t> counters;

  Status Check(const std::string& kind) const {
    for (const auto& [key, version] : newest) {
      const std::string what = kind + " " + key.second + " (namespace " + key.first +
                               "): version " + std::to_string(version) + " is stored but ";
      const auto counter = counters.find(key);
      if (counter == counters.end()) {
        return Status(Code::kDataLoss, what + "the name has no version counter");
      }
      if (counter->second < version) {
        return Status(Code::kDataLoss,
                      what + "the counter is at " + std::to_string(counter->second));
      }
    }
    return Status::Ok();
  }
};

void Note(std::map<Key, int64_t>& newest, Key key, int64_t version) {
  int64_t& known = newest[std::move(key)];
  if (version > known) known = version;
}

Key KeyOf(const std::string& space, const std::string& name) {
  return {ImportedNamespace(space), name};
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
        Note(models.newest, KeyOf(record.model().namespace_(), record.model().name()),
             record.model().version());
        break;
      case v1::StoreRecord::kModelCounter:
        models.counters[KeyOf(record.model_counter().namespace_(), record.model_counter().name())] =
            record.model_counter().last_version();
        break;
      case v1::StoreRecord::kEnvironment:
        Note(environments.newest,
             KeyOf(record.environment().namespace_(), record.environment().name()),
             record.environment().version());
        break;
      case v1::StoreRecord::kEnvironmentCounter:
        environments.counters[KeyOf(record.environment_counter().namespace_(),
                                    record.environment_counter().name())] =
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
