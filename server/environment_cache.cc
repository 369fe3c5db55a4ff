#include "server/environment_cache.h"

#include <algorithm>

#include "convert/occupancy_map_conversion.h"

namespace sightline::server {

storage::StatusOr<std::shared_ptr<const EnvironmentCache::Entry>> EnvironmentCache::Get(
    const std::string& space, const std::string& name, int64_t version) {
  if (version == 0) {
    auto newest = store_.GetEnvironment(space, name, 0, false);
    if (!newest.ok()) return newest.status();
    version = newest->version();
  }
  const Key key{space, name, version};
  {
    std::lock_guard lock(mutex_);
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const auto& entry) { return entry.first == key; });
    if (it != entries_.end()) {
      entries_.splice(entries_.begin(), entries_, it);
      return entries_.front().second;
    }
  }
  // Prepared outside the lock: other maps stay available meanwhile.
  auto stored = store_.GetEnvironment(space, name, version, true);
  if (!stored.ok()) return stored.status();
  core::OccupancyMap map = convert::ToCore(stored->map());
  stored->mutable_map()->clear_cells();
  auto entry = std::make_shared<const Entry>(Entry{std::move(*stored), std::move(map)});
  std::lock_guard lock(mutex_);
  entries_.emplace_front(key, entry);
  if (entries_.size() > capacity_) entries_.pop_back();
  return std::shared_ptr<const Entry>(entry);
}

void EnvironmentCache::Forget(const std::string& space, const std::string& name) {
  std::lock_guard lock(mutex_);
  entries_.remove_if(
      [&](const auto& entry) { return entry.first.space == space && entry.first.name == name; });
}

}  // namespace sightline::server
