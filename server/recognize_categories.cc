#include "server/recognize_categories.h"

#include <algorithm>
#include <utility>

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
  // (name, version); version 0 for the newest.
  std::vector<std::pair<std::string, int64_t>> categories;
  for (const std::string& name : query.categories) categories.emplace_back(name, 0);
  // Over all models, a damaged one is skipped (the cache logs it once); a
  // category asked for by name answers DATA_LOSS.
  const bool all_models = categories.empty();
  if (all_models) {
    // The newest versions, read once: asking the cache per model would
    // copy the whole list for each of a thousand models.
    auto latest = cache.Latest(query.space);
    if (!latest.ok()) return requests::ToGrpc(latest.status());
    categories.assign(latest->begin(), latest->end());
  }
  const core::PresentObjects present(objects);
  for (size_t i = 0; i < categories.size(); ++i) {
    const auto& [name, newest] = categories[i];
    const auto pinned = query.versions.find(name);
    const int64_t version = pinned == query.versions.end() ? newest : pinned->second;
    auto entry = cache.Get(query.space, name, version);
    if (all_models && entry.status().code() == storage::Code::kDataLoss) continue;
    // Over all models, a newest version deleted since the list was read is
    // gone, not an error.
    if (all_models && pinned == query.versions.end() &&
        entry.status().code() == storage::Code::kNotFound)
      continue;
    if (!entry.ok()) {
      if (entry.status().code() == storage::Code::kNotFound) {
        return {grpc::StatusCode::NOT_FOUND,
                "categories[" + std::to_string(i) + "]: " + entry.status().message()};
      }
      return requests::ToGrpc(entry.status());
    }
    const core::SceneRecognizer& recognizer = (*entry)->recognizer;
    // Of a store of many sites' models, most hold no object of the query;
    // passing one over costs less than asking whether the call is cancelled
    // (a lock in gRPC), so only a model recognized checks the budget.
    if (!recognizer.MayAnswer(present, query.options.min_confidence)) continue;
    if (auto s = budget.Check(); !s.ok()) return s;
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
