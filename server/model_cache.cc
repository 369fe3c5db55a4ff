#include "server/model_cache.h"

#include "convert/proto_conversion.h"

namespace sightline::server {

storage::StatusOr<std::map<std::string, int64_t>> ModelCache::Latest(const std::string& space) {
  uint64_t generation = 0;
  {
    std::lock_guard lock(mutex_);
    const auto known = latest_.find(space);
    if (known != latest_.end() && !known->second.invalidated) {
      if (std::chrono::steady_clock::now() - known->second.read_at < refresh_)
        return known->second.versions;
      // Only one caller at a time asks the store once the interval is up;
      // the others answer from what is known, so a slow or hung store holds
      // up one call, not every one.
      if (refreshing_.contains(space)) return known->second.versions;
    }
    refreshing_.insert(space);
    generation = generation_;
  }
  auto latest = store_.LatestModelVersions(space);
  std::lock_guard lock(mutex_);
  refreshing_.erase(space);
  if (!latest.ok()) {
    // The versions known answer until the store does again: recognition
    // goes on from the models in memory.
    if (const auto known = latest_.find(space);
        known != latest_.end() && latest.status().code() == storage::Code::kUnavailable)
      return known->second.versions;
    return latest.status();
  }
  // Current when this call began, so right for this caller; but not kept.
  if (generation != generation_ || writes_running_ > 0) return *latest;
  latest_[space] = Newest{*latest, std::chrono::steady_clock::now(), false};
  // Versions no longer in the store (deleted) leave the cache too.
  const auto gone = [&](const auto& entry) {
    if (entry.first.space != space) return false;
    auto it = latest->find(entry.first.name);
    return it == latest->end() || entry.first.version > it->second;
  };
  std::erase_if(entries_, gone);
  std::erase_if(damaged_, gone);
  return *latest;
}

storage::StatusOr<std::shared_ptr<const ModelCache::Entry>> ModelCache::Get(
    const std::string& space, const std::string& name, int64_t version) {
  if (version == 0) {
    auto latest = Latest(space);
    if (!latest.ok()) return latest.status();
    auto it = latest->find(name);
    if (it == latest->end()) {
      return storage::Status(storage::Code::kNotFound, "model '" + name + "' does not exist");
    }
    version = it->second;
  }
  {
    std::lock_guard lock(mutex_);
    if (auto it = entries_.find({space, name, version}); it != entries_.end()) return it->second;
  }
  auto model = store_.GetModel(space, name, version, /*full=*/true);
  if (model.status().code() == storage::Code::kDataLoss) {
    std::lock_guard lock(mutex_);
    if (damaged_.emplace(Key{space, name, version}, model.status().message()).second) {
      log_.Error("model.damaged", {{"namespace", space},
                                   {"model", name},
                                   {"version", version},
                                   {"error", model.status().message()}});
    }
  }
  if (!model.ok()) return model.status();
  // Compiling happens outside the lock; two threads may race to compile the
  // same model, and the first to finish wins.
  auto entry = std::make_shared<Entry>(
      Entry{v1::SceneModel(), core::SceneRecognizer(convert::ToCore(*model))});
  entry->info = *model;
  for (auto& ism : *entry->info.mutable_isms()) {
    for (auto& member : *ism.mutable_members()) member.clear_relations();
  }
  std::lock_guard lock(mutex_);
  auto [it, inserted] = entries_.emplace(Key{space, name, version}, std::move(entry));
  return it->second;
}

storage::StatusOr<size_t> ModelCache::Preload(const std::string& space) {
  auto latest = Latest(space);
  if (!latest.ok()) return latest.status();
  size_t loaded = 0;
  for (const auto& [name, version] : *latest) {
    auto entry = Get(space, name, version);
    if (entry.ok()) {
      ++loaded;
    } else if (entry.status().code() != storage::Code::kDataLoss) {
      return entry.status();
    }
  }
  return loaded;
}

ModelCache::WriteGuard::WriteGuard(ModelCache& cache, std::string space, std::string name)
    : cache_(cache), space_(std::move(space)), name_(std::move(name)) {
  std::lock_guard lock(cache_.mutex_);
  ++cache_.writes_running_;
  ++cache_.generation_;
}

ModelCache::WriteGuard::~WriteGuard() {
  std::lock_guard lock(cache_.mutex_);
  --cache_.writes_running_;
  ++cache_.generation_;
  cache_.InvalidateLatest();
  const auto written = [&](const auto& entry) {
    return entry.first.space == space_ && entry.first.name == name_;
  };
  std::erase_if(cache_.entries_, written);
  std::erase_if(cache_.damaged_, written);
}

void ModelCache::Changed() {
  std::lock_guard lock(mutex_);
  ++generation_;
  InvalidateLatest();
}

void ModelCache::InvalidateLatest() {
  for (auto& [space, newest] : latest_) newest.invalidated = true;
}

std::vector<std::string> ModelCache::Damaged() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> damaged;
  for (const auto& [key, why] : damaged_) {
    damaged.push_back(key.space + "/" + key.name + " version " + std::to_string(key.version) +
                      ": " + why);
  }
  return damaged;
}

size_t ModelCache::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

}  // namespace sightline::server
