#include <algorithm>
#include <set>

#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "core/pose_prediction/pose_predictor.h"
#include "core/search/detection_fusion.h"
#include "server/next_view.h"
#include "server/recognize_categories.h"
#include "server/rpc_log.h"
#include "server/search_validation.h"
#include "server/services.h"
#include "storage/grpc_status.h"

namespace sightline::server {
namespace {

constexpr double kDefaultMinConfidence = 0.85;  // the original's story 1
constexpr int kDefaultPoseBudget = 1000;
constexpr int kPredictingInstances = 3;  // per category, as PredictPoses
constexpr int kMaxAttempts = 8;          // writes lost to concurrent calls
constexpr int64_t kSweepEveryS = 60;

int64_t NowSeconds() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

const char* StateName(v1::SearchState state) {
  switch (state) {
    case v1::SEARCH_ACTIVE:
      return "active";
    case v1::SEARCH_COMPLETE:
      return "complete";
    case v1::SEARCH_ENDED:
      return "ended";
    case v1::SEARCH_EXPIRED:
      return "expired";
    default:
      return "in no known state";
  }
}

grpc::Status NotActive(const v1::SearchSession& session) {
  return {grpc::StatusCode::FAILED_PRECONDITION, "session_id: search session " + session.id() +
                                                     " is " + StateName(session.state()) +
                                                     "; start a new one"};
}

grpc::Status RecognizeFound(const CallBudget& budget, ModelCache& cache,
                            const v1::SearchSession& session,
                            std::vector<RecognizedInstance>& out) {
  RecognizeQuery query;
  query.space = session.namespace_();
  query.categories.assign(session.categories().begin(), session.categories().end());
  query.versions.insert(session.model_versions().begin(), session.model_versions().end());
  query.options.max_instances = kPredictingInstances;
  return RecognizeCategories(budget, cache, query, convert::ToCore(session.found_objects()), out);
}

// The best instance per sought category; a category is complete when that
// instance holds every object at the session's confidence.
std::set<std::string> Judge(v1::SearchSession& session,
                            const std::vector<RecognizedInstance>& instances) {
  session.clear_instances();
  std::set<std::string> complete;
  for (const std::string& category : session.categories()) {
    const auto best = std::find_if(instances.begin(), instances.end(),
                                   [&](const auto& r) { return r.model->info.name() == category; });
    if (best == instances.end()) continue;
    *session.add_instances() =
        convert::ToProto(best->instance, best->model->recognizer.model(),
                         best->model->info.version(), session.found_objects());
    if (best->instance.missing.empty() &&
        best->instance.confidence >= session.min_confidence() - 1e-9)
      complete.insert(category);
  }
  const bool done = session.completion() == v1::ANY_CATEGORY
                        ? !complete.empty()
                        : complete.size() == static_cast<size_t>(session.categories_size());
  session.set_complete(done);
  if (done) session.set_state(v1::SEARCH_COMPLETE);
  return complete;
}

void SetFound(v1::SearchSession& session, const std::vector<core::ObjectObservation>& found) {
  session.clear_found_objects();
  for (const core::ObjectObservation& object : found)
    *session.add_found_objects() = convert::ToProto(object);
}

}  // namespace

void SearchService::SweepExpired() {
  const int64_t now = NowSeconds();
  int64_t last = last_sweep_s_.load();
  if (now - last < kSweepEveryS || !last_sweep_s_.compare_exchange_strong(last, now)) return;
  const auto clock_now = std::chrono::system_clock::now();
  auto expired =
      c_.store.ExpireSearches(clock_now - c_.session_timeout, clock_now - c_.session_retention);
  if (!expired.ok()) {
    c_.log.Warn("search.sweep_failed", {{"error", expired.status().message()}});
  } else if (*expired > 0) {
    c_.log.Info("search.expired", {{"sessions", *expired}});
  }
}

grpc::Status SearchService::Load(const std::string& space, const std::string& id,
                                 v1::SearchSession& out) {
  SweepExpired();
  auto session = c_.store.GetSearch(space, id);
  if (!session.ok()) {
    if (session.status().code() == storage::Code::kNotFound)
      return {grpc::StatusCode::NOT_FOUND,
              "session_id: no search session " + id + " (never started, or deleted after " +
                  std::to_string(c_.session_retention.count()) + " s)"};
    return ToGrpc(session.status());
  }
  out = std::move(*session);
  const int64_t idle_s = NowSeconds() - out.updated_at().seconds();
  if (out.state() == v1::SEARCH_ACTIVE && idle_s > c_.session_timeout.count()) {
    out.set_state(v1::SEARCH_EXPIRED);
    // A concurrent call may have renewed it meanwhile: then that one stands.
    if (auto expired = c_.store.UpdateSearch(space, out); expired.ok()) {
      out = std::move(*expired);
    } else {
      auto reread = c_.store.GetSearch(space, id);
      if (!reread.ok()) return ToGrpc(reread.status());
      out = std::move(*reread);
    }
  }
  return grpc::Status::OK;
}

storage::StatusOr<std::shared_ptr<const std::vector<core::DemonstratedObject>>>
SearchService::Demonstrated(const std::string& space, const std::string& category,
                            int64_t version) {
  const std::tuple<std::string, std::string, int64_t> key{space, category, version};
  {
    std::lock_guard lock(demonstrated_mutex_);
    if (const auto it = demonstrated_.find(key); it != demonstrated_.end()) return it->second;
  }
  auto model = c_.cache.Get(space, category, version);
  if (!model.ok()) return model.status();
  std::vector<core::Snapshot> snapshots;
  for (const std::string& id : (*model)->info.demonstration_ids()) {
    auto demonstration = c_.store.GetDemonstration(space, id, true);
    // A demonstration deleted since learning adds no places.
    if (!demonstration.ok() && demonstration.status().code() == storage::Code::kNotFound) continue;
    if (!demonstration.ok()) return demonstration.status();
    for (const v1::Snapshot& snapshot : demonstration->snapshots())
      snapshots.push_back(convert::ToCore(snapshot));
  }
  auto objects = std::make_shared<const std::vector<core::DemonstratedObject>>(
      core::DemonstratedObjects(snapshots));
  std::lock_guard lock(demonstrated_mutex_);
  // Versions come and go with learning; a few dozen cover the live ones.
  constexpr std::size_t kMaxCached = 32;
  if (demonstrated_.size() >= kMaxCached) demonstrated_.clear();
  return demonstrated_.try_emplace(key, std::move(objects)).first->second;
}

grpc::Status SearchService::Modify(const std::string& space, const std::string& id,
                                   const Change& change, v1::SearchSession& out) {
  for (int attempt = 1;; ++attempt) {
    v1::SearchSession session;
    if (auto s = Load(space, id, session); !s.ok()) return s;
    if (auto s = change(session); !s.ok()) return s;
    auto updated = c_.store.UpdateSearch(space, session);
    if (updated.ok()) {
      out = std::move(*updated);
      return grpc::Status::OK;
    }
    if (updated.status().code() != storage::Code::kAborted || attempt == kMaxAttempts)
      return ToGrpc(updated.status());
  }
}

grpc::Status SearchService::StartSearch(grpc::ServerContext* context,
                                        const v1::StartSearchRequest* request,
                                        v1::SearchSession* response) {
  RpcLog rpc(c_.log, "StartSearch");
  const CallBudget budget(*context, c_.max_call);
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.SearchService/StartSearch", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateStartSearch(*request, c_.limits); !s.ok()) return rpc.Done(s);
  v1::SearchSession session;
  session.set_namespace_(caller.space);  // what RecognizeFound reads; the store sets it too
  for (int i = 0; i < request->categories_size(); ++i) {
    const std::string& name = request->categories(i);
    if (session.model_versions().count(name) > 0)
      return rpc.Done(Invalid("categories[" + std::to_string(i) + "]", "duplicate of " + name));
    auto model = c_.cache.Get(caller.space, name, 0);
    if (!model.ok()) {
      const grpc::Status s = ToGrpc(model.status());
      return rpc.Done(
          {s.error_code(), "categories[" + std::to_string(i) + "]: " + s.error_message()});
    }
    (*session.mutable_model_versions())[name] = (*model)->info.version();
    session.add_categories(name);
  }
  auto environment = c_.environments.Get(caller.space, request->environment(), 0);
  if (!environment.ok()) {
    const grpc::Status s = ToGrpc(environment.status());
    return rpc.Done({s.error_code(), "environment: " + s.error_message()});
  }
  session.set_environment(request->environment());
  session.set_environment_version((*environment)->info.version());
  *session.mutable_robot_model() = request->robot_model();
  *session.mutable_camera() = request->camera();
  *session.mutable_robot() = request->robot();
  session.set_min_confidence(request->min_confidence() > 0 ? request->min_confidence()
                                                           : kDefaultMinConfidence);
  session.set_completion(request->completion() == v1::COMPLETION_RULE_UNSPECIFIED
                             ? v1::ALL_CATEGORIES
                             : request->completion());
  *session.mutable_parameters() = request->parameters();
  session.set_pose_budget(request->pose_budget() > 0 ? request->pose_budget() : kDefaultPoseBudget);
  session.set_seed(request->seed() == 0 ? 1 : request->seed());
  session.set_state(v1::SEARCH_ACTIVE);
  std::vector<core::ObjectObservation> found;
  core::FuseDetections(found, convert::ToCore(request->objects()), {.symmetries = c_.symmetries});
  SetFound(session, found);
  *session.mutable_searched_views() = request->searched_views();
  session.set_search_demonstrated_places(request->search_demonstrated_places());
  std::vector<RecognizedInstance> instances;
  if (auto s = RecognizeFound(budget, c_.cache, session, instances); !s.ok()) return rpc.Done(s);
  Judge(session, instances);
  auto created = c_.store.CreateSearch(caller.space, session);
  if (!created.ok()) return rpc.Done(ToGrpc(created.status()));
  *response = std::move(*created);
  c_.log.Info("search.started", {{"session", response->id()},
                                 {"categories", response->categories_size()},
                                 {"objects", response->found_objects_size()},
                                 {"searched_views", response->searched_views_size()}});
  return rpc.Done(grpc::Status::OK);
}

grpc::Status SearchService::ReportDetections(grpc::ServerContext* context,
                                             const v1::ReportDetectionsRequest* request,
                                             v1::ReportDetectionsResponse* response) {
  RpcLog rpc(c_.log, "ReportDetections");
  const CallBudget budget(*context, c_.max_call);
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.SearchService/ReportDetections", caller);
      !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateReportDetections(*request, c_.limits); !s.ok()) return rpc.Done(s);
  int new_objects = 0;
  auto change = [&](v1::SearchSession& session) -> grpc::Status {
    if (session.state() != v1::SEARCH_ACTIVE) return NotActive(session);
    std::vector<core::ObjectObservation> found = convert::ToCore(session.found_objects());
    new_objects = core::FuseDetections(found, convert::ToCore(request->objects()),
                                       {.symmetries = c_.symmetries})
                      .new_objects;
    SetFound(session, found);
    *session.add_searched_views() = request->view();
    *session.mutable_robot() = request->view().robot();
    std::vector<RecognizedInstance> instances;
    if (auto s = RecognizeFound(budget, c_.cache, session, instances); !s.ok()) return s;
    Judge(session, instances);
    return grpc::Status::OK;
  };
  v1::SearchSession session;
  if (auto s = Modify(caller.space, request->session_id(), change, session); !s.ok())
    return rpc.Done(s);
  *response->mutable_instances() = session.instances();
  response->set_complete(session.complete());
  response->set_new_objects(new_objects);
  *response->mutable_session() = std::move(session);
  return rpc.Done(grpc::Status::OK);
}

grpc::Status SearchService::NextView(grpc::ServerContext* context,
                                     const v1::NextViewRequest* request,
                                     v1::NextBestViewResponse* response) {
  RpcLog rpc(c_.log, "NextView");
  const CallBudget budget(*context, c_.max_call);
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.SearchService/NextView", caller); !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateId(request->session_id(), "session_id", c_.limits); !s.ok())
    return rpc.Done(s);
  if (request->has_robot()) {
    if (auto s = ValidateRobotState(request->robot(), "robot"); !s.ok()) return rpc.Done(s);
  }
  auto change = [&](v1::SearchSession& session) -> grpc::Status {
    if (session.state() != v1::SEARCH_ACTIVE) return NotActive(session);
    if (request->has_robot()) *session.mutable_robot() = request->robot();
    std::vector<RecognizedInstance> instances;
    if (auto s = RecognizeFound(budget, c_.cache, session, instances); !s.ok()) return s;
    const std::set<std::string> complete = Judge(session, instances);

    // Complete categories need no more looking.
    std::vector<core::PredictionSource> sources;
    std::vector<std::string> source_category;
    for (const RecognizedInstance& r : instances) {
      if (complete.count(r.model->info.name()) > 0) continue;
      sources.push_back({&r.model->recognizer.model(), r.instance});
      source_category.push_back(r.model->info.name());
    }
    core::PredictionOptions options;
    options.pose_budget = session.pose_budget();
    // A fresh draw per step, the same on every replica.
    options.seed = session.seed() + static_cast<uint64_t>(session.views_requested());
    const std::vector<core::PredictedPose> poses =
        core::PredictPoses(sources, convert::ToCore(session.found_objects()), options);
    session.clear_predictions();
    for (const core::PredictedPose& pose : poses)
      *session.add_predictions() = convert::ToProto(pose, source_category[pose.instance]);
    session.set_views_requested(session.views_requested() + 1);

    auto environment = c_.environments.Get(session.namespace_(), session.environment(),
                                           session.environment_version());
    if (!environment.ok()) {
      const grpc::Status s = ToGrpc(environment.status());
      return {s.error_code(),
              "environment " + session.environment() + " of the session: " + s.error_message()};
    }
    auto plan = [&](const std::vector<core::PredictedPose>& on) {
      return PlanNextView(**environment, on, c_.normals, session.robot(), session.robot_model(),
                          session.camera(), session.searched_views(), session.parameters(),
                          c_.nbv_threads);
    };
    if (!poses.empty()) *response = plan(poses);
    if (!poses.empty() && response->found()) return grpc::Status::OK;

    std::vector<core::PredictedPose> places;
    std::vector<std::string> place_category;
    if (session.search_demonstrated_places()) {
      const std::vector<core::ObjectObservation> found = convert::ToCore(session.found_objects());
      std::vector<std::string> incomplete;
      for (const std::string& category : session.categories())
        if (complete.count(category) == 0) incomplete.push_back(category);
      for (const std::string& category : incomplete) {
        auto objects =
            Demonstrated(session.namespace_(), category, session.model_versions().at(category));
        if (!objects.ok()) return ToGrpc(objects.status());
        for (core::PredictedPose& place : core::DemonstratedPlaces(
                 **objects, found, session.pose_budget() / incomplete.size())) {
          places.push_back(std::move(place));
          place_category.push_back(category);
        }
      }
    }
    if (!places.empty()) {
      v1::NextBestViewResponse on_places = plan(places);
      if (on_places.found() || poses.empty()) {
        *response = std::move(on_places);
        response->set_demonstrated(response->found());
        session.clear_predictions();
        for (std::size_t i = 0; i < places.size(); ++i)
          *session.add_predictions() = convert::ToProto(places[i], place_category[i]);
      }
      return grpc::Status::OK;
    }
    if (poses.empty()) {
      response->Clear();
      response->set_found(false);
      response->set_reason(
          sources.empty()
              ? "no predictions: no sought scene has been recognized yet; search without "
                "guidance (e.g. a coverage pattern) until an object of one is found"
              : "no predictions: the recognized scenes have no missing object left");
    }
    return grpc::Status::OK;
  };
  v1::SearchSession session;
  return rpc.Done(Modify(caller.space, request->session_id(), change, session));
}

grpc::Status SearchService::GetSearch(grpc::ServerContext* context,
                                      const v1::GetSearchRequest* request,
                                      v1::SearchSession* response) {
  RpcLog rpc(c_.log, "GetSearch");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.SearchService/GetSearch", caller); !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateId(request->session_id(), "session_id", c_.limits); !s.ok())
    return rpc.Done(s);
  return rpc.Done(Load(caller.space, request->session_id(), *response));
}

grpc::Status SearchService::EndSearch(grpc::ServerContext* context,
                                      const v1::EndSearchRequest* request,
                                      v1::SearchSession* response) {
  RpcLog rpc(c_.log, "EndSearch");
  Caller caller;
  if (auto s = c_.access.Check(*context, "/sightline.v1.SearchService/EndSearch", caller); !s.ok())
    return rpc.Done(s);
  if (auto s = ValidateId(request->session_id(), "session_id", c_.limits); !s.ok())
    return rpc.Done(s);
  v1::SearchSession session;
  if (auto s = Load(caller.space, request->session_id(), session); !s.ok()) return rpc.Done(s);
  // Ending a session that is over already changes nothing.
  if (session.state() != v1::SEARCH_ACTIVE) {
    *response = std::move(session);
    return rpc.Done(grpc::Status::OK);
  }
  auto change = [](v1::SearchSession& s) {
    if (s.state() == v1::SEARCH_ACTIVE) s.set_state(v1::SEARCH_ENDED);
    return grpc::Status::OK;
  };
  return rpc.Done(Modify(caller.space, request->session_id(), change, *response));
}

}  // namespace sightline::server
