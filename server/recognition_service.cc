#include <map>

#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "core/next_best_view/next_best_view.h"
#include "core/pose_prediction/pose_predictor.h"
#include "requests/grpc_status.h"
#include "requests/search_validation.h"
#include "server/next_view.h"
#include "server/recognize_categories.h"
#include "server/services.h"

namespace sightline::server {
namespace {

constexpr int kDefaultPoseBudget = core::PredictionOptions{}.pose_budget;

RecognizeQuery QueryOf(const std::string& space,
                       const google::protobuf::RepeatedPtrField<std::string>& categories,
                       const google::protobuf::Map<std::string, int64_t>& versions) {
  RecognizeQuery query;
  query.space = space;
  query.categories.assign(categories.begin(), categories.end());
  query.versions.insert(versions.begin(), versions.end());
  return query;
}

}  // namespace

grpc::Status RecognitionService::Recognize(grpc::ServerContext* context,
                                           const v1::RecognizeRequest* request,
                                           v1::RecognizeResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateRecognize(*request, c_.limits); !s.ok()) return s;
    RecognizeQuery query =
        QueryOf(call.caller.space, request->categories(), request->model_versions());
    query.options.min_confidence = request->min_confidence();
    query.options.max_instances =
        request->max_instances_per_category() == 0 ? 1 : request->max_instances_per_category();
    query.overrides = CallOverrides(call.caller, request->parameters());
    std::vector<RecognizedInstance> instances;
    if (auto s = RecognizeCategories(call.budget, c_.cache, query,
                                     convert::ToCore(request->objects()), instances);
        !s.ok())
      return s;
    for (const RecognizedInstance& r : instances) {
      *response->add_instances() = convert::ToProto(r.instance, r.model->recognizer.model(),
                                                    r.model->info.version(), request->objects());
    }
    return grpc::Status::OK;
  });
}

grpc::Status RecognitionService::PredictPoses(grpc::ServerContext* context,
                                              const v1::PredictPosesRequest* request,
                                              v1::PredictPosesResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidatePredictPoses(*request, c_.limits); !s.ok()) return s;
    RecognizeQuery query =
        QueryOf(call.caller.space, request->categories(), request->model_versions());
    query.options.min_confidence = request->min_confidence();
    query.options.max_instances = request->max_instances_per_category() == 0
                                      ? core::kPredictingInstances
                                      : request->max_instances_per_category();
    query.overrides = CallOverrides(call.caller, request->parameters());
    const std::vector<core::ObjectObservation> objects = convert::ToCore(request->objects());
    std::vector<RecognizedInstance> instances;
    if (auto s = RecognizeCategories(call.budget, c_.cache, query, objects, instances); !s.ok())
      return s;

    std::vector<core::PredictionSource> sources;
    for (const RecognizedInstance& r : instances)
      sources.push_back({&r.model->recognizer.model(), r.instance});
    core::PredictionOptions options;
    options.pose_budget = request->pose_budget() == 0 ? kDefaultPoseBudget : request->pose_budget();
    options.seed = request->seed() == 0 ? 1 : request->seed();
    const std::vector<core::PredictedPose> poses = core::PredictPoses(sources, objects, options);

    // Only the instances that predicted are returned; poses refer to them.
    std::map<int, int> index_of;
    for (const core::PredictedPose& pose : poses) index_of.emplace(pose.instance, 0);
    for (auto& [source, index] : index_of) {
      index = response->instances_size();
      const RecognizedInstance& r = instances[source];
      *response->add_instances() = convert::ToProto(r.instance, r.model->recognizer.model(),
                                                    r.model->info.version(), request->objects());
    }
    for (core::PredictedPose pose : poses) {
      const std::string& category = instances[pose.instance].model->info.name();
      pose.instance = index_of[pose.instance];
      *response->add_poses() = convert::ToProto(pose, category);
    }
    return grpc::Status::OK;
  });
}

grpc::Status RecognitionService::NextBestView(grpc::ServerContext* context,
                                              const v1::NextBestViewRequest* request,
                                              v1::NextBestViewResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateNextBestView(*request, c_.limits); !s.ok()) return s;
    auto environment = c_.environments.Get(call.caller.space, request->environment(),
                                           request->environment_version());
    if (!environment.ok()) {
      const grpc::Status s = requests::ToGrpc(environment.status());
      return {s.error_code(), "environment: " + s.error_message()};
    }
    if (auto s = call.budget.Check(); !s.ok()) return s;

    core::NormalTable normals = c_.normals;
    convert::MergeNormals(request->object_types(), normals);
    std::vector<core::PredictedPose> poses;
    poses.reserve(request->poses_size());
    for (const v1::PredictedPose& pose : request->poses()) poses.push_back(convert::ToCore(pose));
    return c_.planning.Run(call.budget, [&](int threads) {
      *response = PlanNextView(**environment, poses, normals, request->robot(),
                               request->robot_model(), request->camera(), request->searched_views(),
                               request->parameters(), threads);
      return grpc::Status::OK;
    });
  });
}

}  // namespace sightline::server
