#pragma once
// Occupancy maps ready for the next-best-view search, kept in memory: the
// distance transform of a large map takes longer than a whole NBV, so each
// stored version is prepared once. The newest version of a name is looked up
// in the store on every call (without its cells), so a map put through
// another replica is used at once.

#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "core/next_best_view/occupancy_map.h"
#include "sightline/v1/search.pb.h"
#include "storage/model_store.h"

namespace sightline::server {

class EnvironmentCache {
 public:
  struct Entry {
    v1::Environment info;  // without cells
    core::OccupancyMap map;
  };

  EnvironmentCache(storage::ModelStore& store, size_t capacity)
      : store_(store), capacity_(capacity) {}

  // The given version of `name` in namespace `space`, or the newest for
  // version 0. NOT_FOUND if absent.
  storage::StatusOr<std::shared_ptr<const Entry>> Get(const std::string& space,
                                                      const std::string& name, int64_t version);

  // Forget cached versions of `name` in `space` (after it was deleted).
  void Forget(const std::string& space, const std::string& name);

 private:
  storage::ModelStore& store_;
  const size_t capacity_;
  std::mutex mutex_;
  // Most recently used first.
  struct Key {
    std::string space;
    std::string name;
    int64_t version = 0;
    bool operator==(const Key&) const = default;
  };
  std::list<std::pair<Key, std::shared_ptr<const Entry>>> entries_;
};

}  // namespace sightline::server
