#include "server/recognize_categories.h"

#include <algorithm>

#include "convert/request_conversion.h"
#include "requests/grpc_status.h"

namespace sightline::server {

v1::RecognitionParameters CallOverrides(const Caller& caller,
                                        const v1::RecognitionParameters& request) {
  v1::RecognitionParameters overrides;
  *overrides.mutable_detector_noise() = caller.detector_noise;
  // Merging copies exactly what the request declares: a bin size or angle
  // that is not 0, a noise field that is present.
  overrides.MergeFrom(request);
  return overrides;
}

grpc::Status RecognizeCategories(const CallBudget& budget, ModelCache& cache,
                                 const RecognizeQuery& query,
                                 const std::vector<core::ObjectObservation>& objects,
                                 std::vector<RecognizedInstance>& out) {
  std::vector<std::string> categories = query.categories;
  // Over all models, a damaged one is skipped (the cache logs it once); a
  // category asked for by name answers DATA_LOSS.
  const bool all_models = categories.empty();
  if (all_models) {
    auto latest = cache.Latest(query.space);
    if (!latest.ok()) return requests::ToGrpc(latest.status());
    for (const auto& [name, version] : *latest) categories.push_back(name);
  }
  const core::PresentObjects present(objects);
  for (size_t i = 0; i < categories.size(); ++i) {
    if (auto s = budget.Check(); !s.ok()) return s;
    const std::string& name = categories[i];
    const auto pinned = query.versions.find(name);
    const int64_t version = pinned == query.versions.end() ? 0 : pinned->second;
    auto entry = cache.Get(query.space, name, version);
    if (all_models && entry.status().code() == storage::Code::kDataLoss) continue;
    if (!entry.ok()) {
      if (entry.status().code() == storage::Code::kNotFound) {
        return {grpc::StatusCode::NOT_FOUND,
                "categories[" + std::to_string(i) + "]: " + entry.status().message()};
      }
      return requests::ToGrpc(entry.status());
    }
    const core::SceneRecognizer& recognizer = (*entry)->recognizer;
    // Of a store of many sites' models, most hold no object of the query.
    if (!recognizer.MayAnswer(present, query.options.min_confidence)) continue;
    core::RecognitionOptions options = query.options;
    options.parameters = convert::WithOverrides(recognizer.model().parameters, query.overrides);
    for (core::SceneInstance& instance : recognizer.Recognize(objects, options))
      out.push_back({*entry, std::move(instance)});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const RecognizedInstance& a, const RecognizedInstance& b) {
                     return a.instance.confidence > b.instance.confidence;
                   });
  return grpc::Status::OK;
}

}  // namespace sightline::server
