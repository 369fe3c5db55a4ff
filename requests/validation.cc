#include "requests/validation.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "auth/access_policy.h"
#include "sightline/v1/search.pb.h"

namespace sightline::requests {
namespace {

bool Finite(double v) { return std::isfinite(v); }

bool Bounded(double v) { return std::abs(v) <= kMaxCoordinate; }

grpc::Status ValidateObject(const v1::ObjectObservation& o, const std::string& field,
                            const Limits& limits) {
  if (o.type().empty()) return Invalid(field + ".type", "must not be empty");
  if (auto s = ValidateText(o.type(), field + ".type", limits.max_string_length); !s.ok()) return s;
  if (auto s = ValidateText(o.id(), field + ".id", limits.max_string_length); !s.ok()) return s;
  if (!o.has_pose()) return Invalid(field + ".pose", "is required");
  if (auto s = ValidatePose(o.pose(), field + ".pose"); !s.ok()) return s;
  if (!Finite(o.confidence()) || o.confidence() < 0.0 || o.confidence() > 1.0) {
    return Invalid(field + ".confidence", "must be in [0, 1]");
  }
  return grpc::Status::OK;
}

// The topology-selection options; they mean something only to OPTIMIZED
// (or the default strategy, which is OPTIMIZED).
grpc::Status ValidateSelection(const v1::LearnRequest& request) {
  constexpr double kMaxTimeBudgetS = 24 * 3600;  // a day: beyond is a typo, not a budget
  const bool optimized = request.strategy() == v1::TOPOLOGY_STRATEGY_OPTIMIZED ||
                         request.strategy() == v1::TOPOLOGY_STRATEGY_UNSPECIFIED;
  const bool any = request.optimizer() != v1::OPTIMIZER_UNSPECIFIED || request.seed() != 0 ||
                   request.time_budget_s() != 0 || request.max_evaluations() != 0 ||
                   request.false_positive_weight() != 0 || request.false_negative_weight() != 0 ||
                   request.runtime_weight() != 0;
  if (any && !optimized) {
    return Invalid("strategy",
                   "optimizer, seed, time_budget_s, max_evaluations and the weights apply only to "
                   "TOPOLOGY_STRATEGY_OPTIMIZED");
  }
  if (!v1::Optimizer_IsValid(request.optimizer())) {
    return Invalid("optimizer", "unknown value " + std::to_string(request.optimizer()));
  }
  auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!finite_non_negative(request.time_budget_s()))
    return Invalid("time_budget_s", "must be a finite number of seconds >= 0 (0: the default)");
  if (request.time_budget_s() > kMaxTimeBudgetS)
    return Invalid("time_budget_s",
                   "must be at most " + std::to_string(static_cast<int>(kMaxTimeBudgetS)) + " s");
  if (request.max_evaluations() < 0) return Invalid("max_evaluations", "must not be negative");
  if (!finite_non_negative(request.false_positive_weight()))
    return Invalid("false_positive_weight", "must be finite and >= 0 (0: the default)");
  if (!finite_non_negative(request.false_negative_weight()))
    return Invalid("false_negative_weight", "must be finite and >= 0 (0: the default)");
  if (!finite_non_negative(request.runtime_weight()))
    return Invalid("runtime_weight", "must be finite and >= 0 (0: the default)");
  return grpc::Status::OK;
}

}  // namespace

grpc::Status ValidateText(const std::string& text, const std::string& field, int max_length) {
  if (static_cast<int>(text.size()) > max_length) {
    return Invalid(field, "longer than " + std::to_string(max_length) + " characters");
  }
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const bool c1 = c == 0xC2 && i + 1 < text.size() &&
                    static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
                    static_cast<unsigned char>(text[i + 1]) <= 0x9F;
    if (c < 0x20 || c == 0x7F || c1) {
      char code[8];
      std::snprintf(code, sizeof code, "U+%04X",
                    c1 ? static_cast<unsigned char>(text[i + 1]) : static_cast<unsigned>(c));
      return Invalid(field, std::string("contains the control character ") + code + " at byte " +
                                std::to_string(i));
    }
  }
  return grpc::Status::OK;
}

grpc::Status OverLimit(const std::string& field, long long count, const Limit& limit,
                       const std::string& what) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          field + ": " + std::to_string(count) + " " + what + " exceed the limit of " +
              std::to_string(limit.value) + " (" + std::string(limit.flag) + ")"};
}

grpc::Status OverLimitUncounted(const std::string& field, const Limit& limit,
                                const std::string& what) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          field + ": more than " + std::to_string(limit.value) + " " + what +
              " exceed the limit of " + std::to_string(limit.value) + " (" +
              std::string(limit.flag) + ")"};
}

std::vector<CountedField> CountedFields(const Limits& limits) {
  // Each a size check of Validate<Request> (here and in search_validation.cc)
  // under the field's own name, done whatever else the request holds.
  const auto field = [](const google::protobuf::Descriptor* request, const char* name) {
    return request->FindFieldByName(name);
  };
  const Limit& objects = limits.max_objects_per_request;
  return {
      {field(v1::RecognizeRequest::descriptor(), "objects"), objects, "objects"},
      {field(v1::PredictPosesRequest::descriptor(), "objects"), objects, "objects"},
      {field(v1::NextBestViewRequest::descriptor(), "poses"), limits.max_predicted_poses,
       "predicted poses"},
      {field(v1::NextBestViewRequest::descriptor(), "searched_views"), limits.max_searched_views,
       "views"},
      {field(v1::StartSearchRequest::descriptor(), "searched_views"), limits.max_searched_views,
       "views"},
      {field(v1::StartSearchRequest::descriptor(), "furniture"), objects, "pieces of furniture"},
      {field(v1::StartSearchRequest::descriptor(), "objects"), objects, "objects"},
      {field(v1::ReportDetectionsRequest::descriptor(), "objects"), objects, "objects"},
  };
}

grpc::Status Invalid(const std::string& field, const std::string& message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, field + ": " + message};
}

grpc::Status ValidatePose(const v1::Pose& pose, const std::string& field) {
  const auto& p = pose.position();
  if (!pose.has_position()) return Invalid(field + ".position", "is required");
  if (!Finite(p.x()) || !Finite(p.y()) || !Finite(p.z())) {
    return Invalid(field + ".position", "must be finite (got NaN or infinity)");
  }
  if (!Bounded(p.x()) || !Bounded(p.y()) || !Bounded(p.z())) {
    return Invalid(field + ".position", "must be within ±10000 m on every axis");
  }
  const auto& q = pose.orientation();
  if (!pose.has_orientation()) return Invalid(field + ".orientation", "is required");
  if (!Finite(q.w()) || !Finite(q.x()) || !Finite(q.y()) || !Finite(q.z())) {
    return Invalid(field + ".orientation", "must be finite (got NaN or infinity)");
  }
  if (!Bounded(q.w()) || !Bounded(q.x()) || !Bounded(q.y()) || !Bounded(q.z())) {
    return Invalid(field + ".orientation", "components must be within ±10000");
  }
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (!(norm > 1e-9)) return Invalid(field + ".orientation", "quaternion has zero norm");
  return grpc::Status::OK;
}

grpc::Status ValidateObjects(
    const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects,
    const std::string& field, const Limit& max_objects, const Limits& limits) {
  if (objects.size() > max_objects.value) {
    return OverLimit(field, objects.size(), max_objects, "objects");
  }
  std::map<std::pair<std::string, std::string>, int> seen;
  for (int i = 0; i < objects.size(); ++i) {
    const std::string path = field + "[" + std::to_string(i) + "]";
    if (auto status = ValidateObject(objects[i], path, limits); !status.ok()) return status;
    // Two objects claiming the same instance cannot both be right.
    if (!objects[i].id().empty()) {
      auto [it, inserted] = seen.emplace(std::make_pair(objects[i].type(), objects[i].id()), i);
      if (!inserted) {
        return Invalid(path + ".id", "duplicate of " + field + "[" + std::to_string(it->second) +
                                         "] (" + objects[i].type() + "#" + objects[i].id() + ")");
      }
    }
  }
  return grpc::Status::OK;
}

grpc::Status ValidateName(const std::string& name, const std::string& field, const Limits& limits) {
  if (name.empty()) return Invalid(field, "must not be empty");
  if (static_cast<int>(name.size()) > limits.max_name_length) {
    return Invalid(field, "longer than " + std::to_string(limits.max_name_length) + " characters");
  }
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok)
      return Invalid(field, "'" + name + "' may only contain letters, digits, '_', '-' and '.'");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateId(const std::string& id, const std::string& field, const Limits& limits) {
  if (id.empty()) return Invalid(field, "must not be empty");
  return ValidateText(id, field, limits.max_string_length);
}

grpc::Status ValidateCreateToken(const v1::CreateTokenRequest& request, const Limits& limits) {
  if (request.role() == v1::ROLE_UNSPECIFIED || !v1::Role_IsValid(request.role())) {
    return Invalid("role", "must be ROLE_ROBOT, ROLE_TRAINER or ROLE_ADMIN");
  }
  if (request.namespace_() == auth::kAllNamespaces) {
    if (request.role() != v1::ROLE_ADMIN) {
      return Invalid("namespace", "\"*\" (all namespaces) is for admin tokens only");
    }
  } else if (auto s = ValidateName(request.namespace_(), "namespace", limits); !s.ok()) {
    return s;
  }
  if (auto s = ValidateText(request.description(), "description", limits.max_string_length);
      !s.ok())
    return s;
  return ValidateDetectorNoise(request.detector_noise(), "detector_noise");
}

grpc::Status ValidateHeader(const v1::DemonstrationHeader& header, const Limits& limits) {
  if (auto s = ValidateName(header.category(), "header.category", limits); !s.ok()) return s;
  if (auto s =
          ValidateText(header.idempotency_key(), "header.idempotency_key", limits.max_name_length);
      !s.ok())
    return s;
  if (header.snapshot_count() < 0) return Invalid("header.snapshot_count", "must not be negative");
  if (auto s = ValidateText(header.source(), "header.source", limits.max_source_length); !s.ok())
    return s;
  for (int i = 0; i < header.object_types_size(); ++i) {
    const auto& type = header.object_types(i);
    const std::string path = "header.object_types[" + std::to_string(i) + "]";
    if (type.type().empty()) return Invalid(path + ".type", "must not be empty");
    if (auto s = ValidateText(type.type(), path + ".type", limits.max_string_length); !s.ok())
      return s;
    if (!v1::Symmetry_IsValid(type.symmetry()))
      return Invalid(path + ".symmetry", "not a Symmetry value");
    const auto& a = type.axis();
    if (!Finite(a.x()) || !Finite(a.y()) || !Finite(a.z()) || !Bounded(a.x()) || !Bounded(a.y()) ||
        !Bounded(a.z()))
      return Invalid(path + ".axis", "must be finite, each component within ±10000");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateDetectorNoise(const v1::DetectorNoise& noise, const std::string& field) {
  // Beyond a metre or a right angle a detector does not localize; the bounds
  // also keep the derived tolerances finite.
  constexpr double kMaxPositionM = 1.0;
  constexpr double kMaxAngleDeg = 90.0;
  const auto within = [](double v, double max) { return Finite(v) && v >= 0.0 && v <= max; };
  if (noise.has_position_m() && !within(noise.position_m(), kMaxPositionM)) {
    return Invalid(field + ".position_m", "must be in [0, 1] metres");
  }
  if (noise.has_angle_deg() && !within(noise.angle_deg(), kMaxAngleDeg)) {
    return Invalid(field + ".angle_deg", "must be in [0, 90] degrees");
  }
  return grpc::Status::OK;
}

grpc::Status ValidateParameters(const v1::RecognitionParameters& parameters,
                                const std::string& field) {
  if (!Finite(parameters.bin_size()) || parameters.bin_size() < 0.0 ||
      parameters.bin_size() > 10.0) {
    return Invalid(field + ".bin_size",
                   "must be in (0, 10] metres (0: derived from the detector noise)");
  }
  if (!Finite(parameters.max_angle_deg()) || parameters.max_angle_deg() < 0.0 ||
      parameters.max_angle_deg() > 180.0) {
    return Invalid(field + ".max_angle_deg",
                   "must be in (0, 180] degrees (0: derived from the detector noise)");
  }
  return ValidateDetectorNoise(parameters.detector_noise(), field + ".detector_noise");
}

grpc::Status ValidateLearn(const v1::LearnRequest& request, const Limits& limits) {
  if (auto s = ValidateName(request.category(), "category", limits); !s.ok()) return s;
  switch (request.strategy()) {
    case v1::TOPOLOGY_STRATEGY_UNSPECIFIED:
    case v1::TOPOLOGY_STRATEGY_STAR:
    case v1::TOPOLOGY_STRATEGY_COMPLETE:
    case v1::TOPOLOGY_STRATEGY_HEURISTIC:
    case v1::TOPOLOGY_STRATEGY_OPTIMIZED:
      if (request.relations_size() > 0) {
        return Invalid("relations", "only allowed with strategy TOPOLOGY_STRATEGY_EXPLICIT");
      }
      break;
    case v1::TOPOLOGY_STRATEGY_EXPLICIT:
      if (request.relations_size() == 0) {
        return Invalid("relations",
                       "strategy TOPOLOGY_STRATEGY_EXPLICIT needs at least one relation");
      }
      break;
    default:
      return Invalid("strategy", "unknown value " + std::to_string(request.strategy()));
  }
  if (request.relations_size() > limits.max_relations.value) {
    return OverLimit("relations", request.relations_size(), limits.max_relations, "relations");
  }
  for (int i = 0; i < request.relations_size(); ++i) {
    const std::string path = "relations[" + std::to_string(i) + "]";
    if (request.relations(i).a().type().empty())
      return Invalid(path + ".a.type", "must not be empty");
    if (request.relations(i).b().type().empty())
      return Invalid(path + ".b.type", "must not be empty");
  }
  if (request.has_star_center() && request.strategy() != v1::TOPOLOGY_STRATEGY_STAR) {
    return Invalid("star_center", "only allowed with strategy TOPOLOGY_STRATEGY_STAR");
  }
  if (request.has_star_center() && request.star_center().type().empty()) {
    return Invalid("star_center.type", "must not be empty");
  }
  if (auto s = ValidateParameters(request.parameters(), "parameters"); !s.ok()) return s;
  if (auto s = ValidateSelection(request); !s.ok()) return s;
  for (int i = 0; i < request.object_types_size(); ++i) {
    if (request.object_types(i).type().empty()) {
      return Invalid("object_types[" + std::to_string(i) + "].type", "must not be empty");
    }
  }
  return grpc::Status::OK;
}

grpc::Status ValidateRecognize(const v1::RecognizeRequest& request, const Limits& limits) {
  if (auto s =
          ValidateObjects(request.objects(), "objects", limits.max_objects_per_request, limits);
      !s.ok()) {
    return s;
  }
  for (int i = 0; i < request.categories_size(); ++i) {
    if (auto s =
            ValidateName(request.categories(i), "categories[" + std::to_string(i) + "]", limits);
        !s.ok()) {
      return s;
    }
  }
  for (const auto& [name, version] : request.model_versions()) {
    if (auto s = ValidateName(name, "model_versions", limits); !s.ok()) return s;
    if (version < 0) return Invalid("model_versions[" + name + "]", "must not be negative");
  }
  if (!Finite(request.min_confidence()) || request.min_confidence() < 0.0 ||
      request.min_confidence() > 1.0) {
    return Invalid("min_confidence", "must be in [0, 1]");
  }
  if (request.max_instances_per_category() < -1) {
    return Invalid("max_instances_per_category", "must be -1 (all), 0 (default 1) or positive");
  }
  return ValidateParameters(request.parameters(), "parameters");
}

grpc::Status ValidateListing(const std::string& filter, const std::string& field, int page_size,
                             const Limits& limits) {
  if (!filter.empty()) {
    if (auto s = ValidateName(filter, field, limits); !s.ok()) return s;
  }
  if (page_size < 0) return Invalid("page_size", "must not be negative");
  return grpc::Status::OK;
}

}  // namespace sightline::requests
