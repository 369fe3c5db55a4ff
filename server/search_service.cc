#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "core/pose_prediction/pose_predictor.h"
#include "core/search/detection_fusion.h"
#include "core/search/search_step.h"
#include "requests/grpc_status.h"
#include "requests/search_validation.h"
#include "server/next_view.h"
#include "server/recognize_categories.h"
#include "server/services.h"

namespace sightline::server {
namespace {

constexpr double kDefaultMinConfidence = core::JudgeOptions{}.min_confidence;
constexpr int kDefaultPoseBudget = core::SearchStepOptions{}.pose_budget;
constexpr int kMaxAttempts = 8;  // writes lost to concurrent calls
constexpr int64_t kSweepEveryS = 60;

// The direct search's hypotheses over `furniture` (the map's occupied cells
// when none), those no view can cover marked so.
std::shared_ptr<const std::vector<core::DirectHypothesis>> MarkedHypotheses(
    const core::OccupancyMap& map, const std::vector<core::SupportBox>& furniture,
    const core::DirectSearchOptions& options, const core::CameraModel& camera) {
  std::vector<core::DirectHypothesis> hypotheses = core::DirectHypotheses(map, furniture, options);
  core::MarkReachable(hypotheses, map, camera, options);
  return std::make_shared<const std::vector<core::DirectHypothesis>>(std::move(hypotheses));
}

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
  query.options.max_instances = core::kPredictingInstances;
  query.overrides = session.recognition_parameters();
  return RecognizeCategories(budget, cache, query, convert::ToCore(session.found_objects()), out);
}

std::vector<std::string> Categories(const v1::SearchSession& session) {
  return {session.categories().begin(), session.categories().end()};
}

// Their models stay `instances`': the result lives no longer than they do.
std::vector<core::CategoryInstance> ToCategoryInstances(
    const std::vector<RecognizedInstance>& instances) {
  std::vector<core::CategoryInstance> out;
  out.reserve(instances.size());
  for (const RecognizedInstance& r : instances)
    out.push_back({r.model->info.name(), &r.model->recognizer.model(), r.instance});
  return out;
}

// The session's best instance per sought category and whether it is
// complete, as `judgement` of `instances` has them.
void SetJudgement(v1::SearchSession& session, const std::vector<RecognizedInstance>& instances,
                  const core::Judgement& judgement) {
  session.clear_instances();
  for (const int best : judgement.best) {
    if (best < 0) continue;
    const RecognizedInstance& r = instances[best];
    *session.add_instances() = convert::ToProto(r.instance, r.model->recognizer.model(),
                                                r.model->info.version(), session.found_objects());
  }
  session.set_complete(judgement.done);
  if (judgement.done) session.set_state(v1::SEARCH_COMPLETE);
}

// Judges the session by `instances`, best first.
void Judge(v1::SearchSession& session, const std::vector<RecognizedInstance>& instances) {
  SetJudgement(session, instances,
               core::JudgeCategories(Categories(session), ToCategoryInstances(instances),
                                     convert::StepOptions(session).judge));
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
    return requests::ToGrpc(session.status());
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
      if (!reread.ok()) return requests::ToGrpc(reread.status());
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

std::shared_ptr<const std::vector<core::DirectHypothesis>> SearchService::DirectHypotheses(
    const std::string& space, const EnvironmentCache::Entry& environment,
    const core::DirectSearchOptions& options, const core::CameraModel& camera) {
  std::vector<double> varies{options.clearance,     options.view_height,
                             options.view_distance, options.tilt_min,
                             options.tilt_max,      camera.fov_x_deg,
                             camera.fov_y_deg,      camera.limits.near,
                             camera.limits.far,     camera.RadiusFor(core::kDirectSearchType)};
  for (const Eigen::Vector3d& lens : camera.lenses)
    varies.insert(varies.end(), {lens.x(), lens.y(), lens.z()});
  const std::tuple<std::string, std::string, int64_t, std::vector<double>> key{
      space, environment.info.name(), environment.info.version(), std::move(varies)};
  {
    std::lock_guard lock(direct_mutex_);
    if (const auto it = direct_.find(key); it != direct_.end()) return it->second;
  }
  // Without the robot's furniture the map's occupied cells are the surfaces.
  auto hypotheses = MarkedHypotheses(environment.map, {}, options, camera);
  std::lock_guard lock(direct_mutex_);
  constexpr std::size_t kMaxCached = 32;  // environments × robot kinds in use
  if (direct_.size() >= kMaxCached) direct_.clear();
  return direct_.try_emplace(key, std::move(hypotheses)).first->second;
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
      return requests::ToGrpc(updated.status());
  }
}

grpc::Status SearchService::StartSearch(grpc::ServerContext* context,
                                        const v1::StartSearchRequest* request,
                                        v1::SearchSession* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateStartSearch(*request, c_.limits); !s.ok()) return s;
    // A soft cap: replicas starting sessions at the same moment may pass it
    // by one each.
    auto active = c_.store.CountActiveSearches(call.caller.space);
    if (!active.ok()) return requests::ToGrpc(active.status());
    if (const requests::Limit& cap = c_.limits.max_active_sessions; *active >= cap.value) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "session: namespace " + call.caller.space + " has " + std::to_string(*active) +
                  " active search sessions, the limit (" + std::string(cap.flag) +
                  "); end finished ones (EndSearch) or let idle ones expire (--session-timeout " +
                  std::to_string(c_.session_timeout.count()) + " s)"};
    }
    v1::SearchSession session;
    session.set_namespace_(call.caller.space);  // what RecognizeFound reads; the store sets it too
    for (int i = 0; i < request->categories_size(); ++i) {
      const std::string& name = request->categories(i);
      if (session.model_versions().count(name) > 0)
        return requests::Invalid("categories[" + std::to_string(i) + "]", "duplicate of " + name);
      auto model = c_.cache.Get(call.caller.space, name, 0);
      if (!model.ok()) {
        const grpc::Status s = requests::ToGrpc(model.status());
        return {s.error_code(), "categories[" + std::to_string(i) + "]: " + s.error_message()};
      }
      (*session.mutable_model_versions())[name] = (*model)->info.version();
      session.add_categories(name);
    }
    auto environment = c_.environments.Get(call.caller.space, request->environment(), 0);
    if (!environment.ok()) {
      const grpc::Status s = requests::ToGrpc(environment.status());
      return {s.error_code(), "environment: " + s.error_message()};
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
    session.set_pose_budget(request->pose_budget() > 0 ? request->pose_budget()
                                                       : kDefaultPoseBudget);
    session.set_seed(request->seed() == 0 ? 1 : request->seed());
    session.set_state(v1::SEARCH_ACTIVE);
    std::vector<core::ObjectObservation> found;
    core::FuseDetections(found, convert::ToCore(request->objects()), {.symmetries = c_.symmetries});
    SetFound(session, found);
    *session.mutable_searched_views() = request->searched_views();
    session.set_search_demonstrated_places(request->search_demonstrated_places());
    session.set_direct_search(request->direct_search() != v1::DIRECT_SEARCH_OFF);
    *session.mutable_furniture() = request->furniture();
    *session.mutable_recognition_parameters() =
        CallOverrides(call.caller, request->recognition_parameters());
    std::vector<RecognizedInstance> instances;
    if (auto s = RecognizeFound(call.budget, c_.cache, session, instances); !s.ok()) return s;
    Judge(session, instances);
    auto created = c_.store.CreateSearch(call.caller.space, session);
    if (!created.ok()) return requests::ToGrpc(created.status());
    *response = std::move(*created);
    c_.log.Info("search.started", {{"session", response->id()},
                                   {"categories", response->categories_size()},
                                   {"objects", response->found_objects_size()},
                                   {"searched_views", response->searched_views_size()}});
    return grpc::Status::OK;
  });
}

grpc::Status SearchService::ReportDetections(grpc::ServerContext* context,
                                             const v1::ReportDetectionsRequest* request,
                                             v1::ReportDetectionsResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateReportDetections(*request, c_.limits); !s.ok()) return s;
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
      if (auto s = RecognizeFound(call.budget, c_.cache, session, instances); !s.ok()) return s;
      Judge(session, instances);
      return grpc::Status::OK;
    };
    v1::SearchSession session;
    if (auto s = Modify(call.caller.space, request->session_id(), change, session); !s.ok())
      return s;
    *response->mutable_instances() = session.instances();
    response->set_complete(session.complete());
    response->set_new_objects(new_objects);
    *response->mutable_session() = std::move(session);
    return grpc::Status::OK;
  });
}

grpc::Status SearchService::NextView(grpc::ServerContext* context,
                                     const v1::NextViewRequest* request,
                                     v1::NextBestViewResponse* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->session_id(), "session_id", c_.limits); !s.ok())
      return s;
    if (request->has_robot()) {
      if (auto s = requests::ValidateRobotState(request->robot(), "robot"); !s.ok()) return s;
    }
    int threads = 1;  // the planning pool's share for this call
    auto change = [&](v1::SearchSession& session) -> grpc::Status {
      if (session.state() != v1::SEARCH_ACTIVE) return NotActive(session);
      if (request->has_robot()) *session.mutable_robot() = request->robot();
      std::vector<RecognizedInstance> instances;
      if (auto s = RecognizeFound(call.budget, c_.cache, session, instances); !s.ok()) return s;
      auto environment = c_.environments.Get(session.namespace_(), session.environment(),
                                             session.environment_version());
      if (!environment.ok()) {
        const grpc::Status s = requests::ToGrpc(environment.status());
        return {s.error_code(),
                "environment " + session.environment() + " of the session: " + s.error_message()};
      }
      auto plan = [&](const std::vector<core::PredictedPose>& on) {
        return PlanView(**environment, on, c_.normals, session.robot(), session.robot_model(),
                        session.camera(), session.searched_views(), session.parameters(), threads);
      };
      grpc::Status unavailable;  // why the demonstrated objects of a category could not be read
      auto demonstrated = [&](const std::string& category)
          -> std::shared_ptr<const std::vector<core::DemonstratedObject>> {
        auto objects =
            Demonstrated(session.namespace_(), category, session.model_versions().at(category));
        if (!objects.ok()) {
          unavailable = requests::ToGrpc(objects.status());
          return nullptr;
        }
        return *objects;
      };
      core::DirectSearchProgress direct_progress;
      grpc::Status types_unavailable;  // why a sought model's types could not be read
      auto direct = [&]() -> core::PlannedView {
        std::vector<std::string> types;
        for (const std::string& category : session.categories()) {
          auto model =
              c_.cache.Get(session.namespace_(), category, session.model_versions().at(category));
          if (!model.ok()) {
            types_unavailable = requests::ToGrpc(model.status());
            return {};
          }
          for (const v1::ModelObject& object : (*model)->info.objects())
            if (std::find(types.begin(), types.end(), object.type()) == types.end())
              types.push_back(object.type());
        }
        const core::DirectSearchOptions options =
            DirectOptions(session.robot_model(), session.camera());
        const core::CameraModel camera = DirectCamera(session.camera(), types);
        // Hypotheses on the robot's furniture are its session's own; those over
        // the map are shared by every session on the environment.
        const auto hypotheses =
            session.furniture().empty()
                ? DirectHypotheses(session.namespace_(), **environment, options, camera)
                : MarkedHypotheses((*environment)->map, convert::ToCore(session.furniture()),
                                   options, camera);
        return PlanDirectView(**environment, *hypotheses, types, session.robot(),
                              session.robot_model(), session.camera(), session.searched_views(),
                              session.parameters(), threads, direct_progress);
      };
      // Only the planning runs on the planning pool: the store's write lock
      // is not held by a thread of low priority.
      core::SearchStepResult step;
      if (auto s = c_.planning.Run(call.budget,
                                   [&](int planning_threads) {
                                     threads = planning_threads;
                                     step = core::SearchStep(
                                         Categories(session), ToCategoryInstances(instances),
                                         convert::ToCore(session.found_objects()),
                                         convert::StepOptions(session), plan, demonstrated, direct);
                                     return grpc::Status::OK;
                                   });
          !s.ok())
        return s;
      if (!step.unavailable_category.empty()) return unavailable;
      if (!types_unavailable.ok()) return types_unavailable;

      SetJudgement(session, instances, step.judgement);
      session.clear_predictions();
      for (std::size_t i = 0; i < step.predictions.size(); ++i)
        *session.add_predictions() =
            convert::ToProto(step.predictions[i], step.prediction_categories[i]);
      session.set_views_requested(session.views_requested() + 1);
      response->Clear();
      convert::ToProto(step.view, *response);
      response->set_demonstrated(step.demonstrated);
      if (step.direct) {
        response->set_direct(true);
        response->set_direct_places(direct_progress.places);
        response->set_direct_places_seen(direct_progress.places_seen);
      }
      return grpc::Status::OK;
    };
    v1::SearchSession session;
    return Modify(call.caller.space, request->session_id(), change, session);
  });
}

grpc::Status SearchService::GetSearch(grpc::ServerContext* context,
                                      const v1::GetSearchRequest* request,
                                      v1::SearchSession* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->session_id(), "session_id", c_.limits); !s.ok())
      return s;
    return Load(call.caller.space, request->session_id(), *response);
  });
}

grpc::Status SearchService::EndSearch(grpc::ServerContext* context,
                                      const v1::EndSearchRequest* request,
                                      v1::SearchSession* response) {
  return Serve(c_, *context, [&](const Call& call) -> grpc::Status {
    if (auto s = requests::ValidateId(request->session_id(), "session_id", c_.limits); !s.ok())
      return s;
    v1::SearchSession session;
    if (auto s = Load(call.caller.space, request->session_id(), session); !s.ok()) return s;
    // Ending a session that is over already changes nothing.
    if (session.state() != v1::SEARCH_ACTIVE) {
      *response = std::move(session);
      return grpc::Status::OK;
    }
    auto change = [](v1::SearchSession& s) {
      if (s.state() == v1::SEARCH_ACTIVE) s.set_state(v1::SEARCH_ENDED);
      return grpc::Status::OK;
    };
    return Modify(call.caller.space, request->session_id(), change, *response);
  });
}

}  // namespace sightline::server
