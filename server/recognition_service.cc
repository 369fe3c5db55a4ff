#include <map>

#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "core/next_best_view/next_best_view.h"
#include "core/pose_prediction/pose_predictor.h"
#include "server/next_view.h"
#include "server/recognize_categories.h"
#include "server/rpc_log.h"
#include "server/search_validation.h"
#include "server/services.h"
#include "storage/grpc_status.h"

namespace sightline::server {
namespace {

constexpr int kDefaultPredictingInstances = 3;
constexpr int kDefaultPoseBudget = 1000;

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
  RpcLog rpc(c_.log, "Recognize");
  const CallBudget budget(*context, c_.max_call);
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.RecognitionService/Recognize", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateRecognize(*request, c_.limits); !s.ok()) return rpc.Done(s);
  RecognizeQuery query = QueryOf(caller.space, request->categories(), request->model_versions());
  query.options.min_confidence = request->min_confidence();
  query.options.max_instances =
      request->max_instances_per_category() == 0 ? 1 : request->max_instances_per_category();
  if (request->has_parameters()) query.parameters = &request->parameters();
  std::vector<RecognizedInstance> instances;
  if (auto s = RecognizeCategories(budget, c_.cache, query, convert::ToCore(request->objects()),
                                   instances);
      !s.ok())
    return rpc.Done(s);
  for (const RecognizedInstance& r : instances) {
    *response->add_instances() = convert::ToProto(r.instance, r.model->recognizer.model(),
                                                  r.model->info.version(), request->objects());
  }
  return rpc.Done(grpc::Status::OK);
}

grpc::Status RecognitionService::PredictPoses(grpc::ServerContext* context,
                                              const v1::PredictPosesRequest* request,
                                              v1::PredictPosesResponse* response) {
  RpcLog rpc(c_.log, "PredictPoses");
  const CallBudget budget(*context, c_.max_call);
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.RecognitionService/PredictPoses", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidatePredictPoses(*request, c_.limits); !s.ok()) return rpc.Done(s);
  RecognizeQuery query = QueryOf(caller.space, request->categories(), request->model_versions());
  query.options.min_confidence = request->min_confidence();
  query.options.max_instances = request->max_instances_per_category() == 0
                                    ? kDefaultPredictingInstances
                                    : request->max_instances_per_category();
  const std::vector<core::ObjectObservation> objects = convert::ToCore(request->objects());
  std::vector<RecognizedInstance> instances;
  if (auto s = RecognizeCategories(budget, c_.cache, query, objects, instances); !s.ok())
    return rpc.Done(s);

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
  return rpc.Done(grpc::Status::OK);
}

grpc::Status RecognitionService::NextBestView(grpc::ServerContext* context,
                                              const v1::NextBestViewRequest* request,
                                              v1::NextBestViewResponse* response) {
  RpcLog rpc(c_.log, "NextBestView");
  const CallBudget budget(*context, c_.max_call);
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.RecognitionService/NextBestView", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateNextBestView(*request, c_.limits); !s.ok()) return rpc.Done(s);
  auto environment =
      c_.environments.Get(caller.space, request->environment(), request->environment_version());
  if (!environment.ok()) {
    const grpc::Status s = ToGrpc(environment.status());
    return rpc.Done({s.error_code(), "environment: " + s.error_message()});
  }
  if (auto s = budget.Check(); !s.ok()) return rpc.Done(s);

  core::NormalTable normals = c_.normals;
  convert::MergeNormals(request->object_types(), normals);
  std::vector<core::PredictedPose> poses;
  poses.reserve(request->poses_size());
  for (const v1::PredictedPose& pose : request->poses()) poses.push_back(convert::ToCore(pose));
  *response = PlanNextView(**environment, poses, normals, request->robot(), request->robot_model(),
                           request->camera(), request->searched_views(), request->parameters(),
                           c_.nbv_threads);
  return rpc.Done(grpc::Status::OK);
}

}  // namespace sightline::server
