#pragma once
// Recognition over several categories with the cached models: the shared
// first step of Recognize, PredictPoses and the search sessions.

#include <grpcpp/grpcpp.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/scene_recognizer.h"
#include "server/access_control.h"
#include "server/call_budget.h"
#include "server/model_cache.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::server {

struct RecognizeQuery {
  std::string space;                        // the caller's namespace: its models only
  std::vector<std::string> categories;      // empty: every model of the namespace
  std::map<std::string, int64_t> versions;  // pinned; others use the newest
  core::RecognitionOptions options;
  // Overrides of the models' tolerances (convert::WithOverrides); unset
  // fields keep each model's.
  v1::RecognitionParameters overrides;
};

struct RecognizedInstance {
  std::shared_ptr<const ModelCache::Entry> model;
  core::SceneInstance instance;
};

// The overrides of a call's tolerances: the fields `request` declares over
// the detector noise the caller's token declares, so a call's tolerances come
// from the request, then the token, then the model, then core's default.
v1::RecognitionParameters CallOverrides(const Caller& caller,
                                        const v1::RecognitionParameters& request);

// Instances of every category, best first (ties keep the category order).
// NOT_FOUND naming categories[i] for an unknown model; the budget's status
// once it is spent.
grpc::Status RecognizeCategories(const CallBudget& budget, ModelCache& cache,
                                 const RecognizeQuery& query,
                                 const std::vector<core::ObjectObservation>& objects,
                                 std::vector<RecognizedInstance>& out);

}  // namespace sightline::server
