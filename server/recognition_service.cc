#include <algorithm>

#include "convert/proto_conversion.h"
#include "server/rpc_log.h"
#include "server/services.h"
#include "server/status_mapping.h"

namespace sightline::server {

grpc::Status RecognitionService::Recognize(grpc::ServerContext* context,
                                           const v1::RecognizeRequest* request,
                                           v1::RecognizeResponse* response) {
  RpcLog rpc(c_.log, "Recognize");
  if (auto s = ValidateRecognize(*request, c_.limits); !s.ok()) return rpc.Done(s);

  std::vector<std::string> categories(request->categories().begin(), request->categories().end());
  if (categories.empty()) {
    auto latest = c_.cache.Latest();
    if (!latest.ok()) return rpc.Done(ToGrpc(latest.status()));
    for (const auto& [name, version] : *latest) categories.push_back(name);
  }
  core::RecognitionOptions options;
  options.min_confidence = request->min_confidence();
  options.max_instances =
      request->max_instances_per_category() == 0 ? 1 : request->max_instances_per_category();
  const std::vector<core::ObjectObservation> objects = convert::ToCore(request->objects());

  for (size_t i = 0; i < categories.size(); ++i) {
    if (context->IsCancelled())
      return rpc.Done({grpc::StatusCode::CANCELLED, "cancelled by the client"});
    const std::string& name = categories[i];
    const auto pinned = request->model_versions().find(name);
    const int64_t version = pinned == request->model_versions().end() ? 0 : pinned->second;
    auto entry = c_.cache.Get(name, version);
    if (!entry.ok()) {
      if (entry.status().code() == storage::Code::kNotFound) {
        return rpc.Done({grpc::StatusCode::NOT_FOUND,
                         "categories[" + std::to_string(i) + "]: " + entry.status().message()});
      }
      return rpc.Done(ToGrpc(entry.status()));
    }
    const core::SceneRecognizer& recognizer = (*entry)->recognizer;
    core::RecognitionOptions model_options = options;
    // Tolerances given only in part keep the model's value for the rest.
    if (request->has_parameters()) {
      core::RecognitionParameters parameters = recognizer.model().parameters;
      if (request->parameters().bin_size() > 0)
        parameters.bin_size = request->parameters().bin_size();
      if (request->parameters().max_angle_deg() > 0)
        parameters.max_angle_deg = request->parameters().max_angle_deg();
      model_options.parameters = parameters;
    }
    for (const auto& instance : recognizer.Recognize(objects, model_options)) {
      *response->add_instances() = convert::ToProto(instance, recognizer.model(),
                                                    (*entry)->info.version(), request->objects());
    }
  }
  std::stable_sort(response->mutable_instances()->begin(), response->mutable_instances()->end(),
                   [](const v1::SceneInstance& a, const v1::SceneInstance& b) {
                     return a.confidence() > b.confidence();
                   });
  return rpc.Done(grpc::Status::OK);
}

}  // namespace sightline::server
