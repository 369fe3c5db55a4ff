#pragma once
// Scene models compiled for recognition, kept in memory. The newest version
// of a model is looked up in the store at most once per refresh interval
// (and at once after this process wrote one), so a model learned by another
// process is used within that interval.

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/scene_recognizer.h"
#include "sightline/v1/model.pb.h"
#include "storage/model_store.h"

namespace sightline::server {

class ModelCache {
 public:
  struct Entry {
    v1::SceneModel info;  // BASIC view
    core::SceneRecognizer recognizer;
  };

  ModelCache(storage::ModelStore& store, std::chrono::milliseconds refresh)
      : store_(store), refresh_(refresh) {}

  // The given version, or the newest for version 0. NOT_FOUND if absent.
  storage::StatusOr<std::shared_ptr<const Entry>> Get(const std::string& name, int64_t version);

  // The newest version of every model.
  storage::StatusOr<std::map<std::string, int64_t>> Latest();

  // Forget everything cached (after a local write).
  void Invalidate();

  size_t size() const;

 private:
  storage::ModelStore& store_;
  const std::chrono::milliseconds refresh_;
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int64_t>, std::shared_ptr<const Entry>> entries_;
  std::map<std::string, int64_t> latest_;
  std::chrono::steady_clock::time_point latest_at_{};
  bool latest_valid_ = false;
};

}  // namespace sightline::server
