#pragma once
// Scene models compiled for recognition, kept in memory, per namespace. The
// newest versions of a namespace's models are looked up in the store at most
// once per refresh interval (and at once after this process wrote one), so a
// model learned by another process is used within that interval. A version
// whose stored record is damaged is remembered (and logged once) so that
// /readyz and /metrics can name it while recognition skips it.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/scene_recognizer.h"
#include "server/logger.h"
#include "sightline/v1/model.pb.h"
#include "storage/model_store.h"

namespace sightline::server {

class ModelCache {
 public:
  struct Entry {
    v1::SceneModel info;  // BASIC view
    core::SceneRecognizer recognizer;
  };

  ModelCache(storage::ModelStore& store, std::chrono::milliseconds refresh, Logger& log)
      : store_(store), refresh_(refresh), log_(log) {}

  // The given version of `name` in namespace `space`, or the newest for
  // version 0. NOT_FOUND if absent, DATA_LOSS if its record is damaged.
  storage::StatusOr<std::shared_ptr<const Entry>> Get(const std::string& space,
                                                      const std::string& name, int64_t version);

  // The newest version of every model of namespace `space`; while the
  // store is unreachable, the newest known.
  storage::StatusOr<std::map<std::string, int64_t>> Latest(const std::string& space);

  // Loads the newest version of every model of `space` (damaged ones are
  // remembered, as by Get), so the first call is as fast as later ones;
  // returns how many are loaded.
  storage::StatusOr<size_t> Preload(const std::string& space);

  // Held around a local write of model `name` in `space` to the store, from
  // before it until after it committed: no store read that overlaps the
  // write is cached (it may predate the commit, and later callers would see
  // the version go back); when the guard ends the newest versions are read
  // again and that model's compiled versions are forgotten (a deleted one
  // must not answer). Other models stay compiled: versions never change.
  class WriteGuard {
   public:
    WriteGuard(ModelCache& cache, std::string space, std::string name);
    ~WriteGuard();
    WriteGuard(const WriteGuard&) = delete;
    WriteGuard& operator=(const WriteGuard&) = delete;

   private:
    ModelCache& cache_;
    std::string space_;
    std::string name_;
  };
  WriteGuard Writing(std::string space, std::string name) {
    return WriteGuard(*this, std::move(space), std::move(name));
  }

  // Another process wrote or deleted a model version (the store said so):
  // the next lookup asks the store for the newest versions again.
  void Changed();

  size_t size() const;
  // The damaged versions met since the newest versions were last read, as
  // "<namespace>/<name> version <n>: <why>".
  std::vector<std::string> Damaged() const;

 private:
  storage::ModelStore& store_;
  const std::chrono::milliseconds refresh_;
  mutable std::mutex mutex_;
  struct Key {
    std::string space;
    std::string name;
    int64_t version = 0;
    auto operator<=>(const Key&) const = default;
  };
  struct Newest {
    std::map<std::string, int64_t> versions;
    std::chrono::steady_clock::time_point read_at;
    // A write made it out of date: the next lookup must ask the store (and
    // only answers from it if the store is unreachable).
    bool invalidated = false;
  };
  void InvalidateLatest();  // needs mutex_
  Logger& log_;
  std::map<Key, std::shared_ptr<const Entry>> entries_;
  std::map<Key, std::string> damaged_;    // why each is unreadable
  std::map<std::string, Newest> latest_;  // by namespace
  std::set<std::string> refreshing_;      // namespaces whose newest versions are being read
  // Bumped when a write starts and when it ends; a read caches its answer
  // only if no write started or ended while it ran and none is running.
  uint64_t generation_ = 0;
  int writes_running_ = 0;
};

}  // namespace sightline::server
