#pragma once
// Request validation: every RPC checks its input here before anything else
// runs, and answers INVALID_ARGUMENT (or RESOURCE_EXHAUSTED for oversized
// input) with a message that starts with the offending field's path.

#include <grpcpp/support/status.h>

#include <string>
#include <string_view>
#include <vector>

#include "google/protobuf/repeated_ptr_field.h"
#include "sightline/v1/admin.pb.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::requests {

// A limit an operator sets with `flag`; a refusal names the flag.
struct Limit {
  long long value;
  std::string_view flag;
  std::string_view help;
};

struct Limits {
  Limit max_objects_per_request{10000, "--max-objects",
                                "objects in one Recognize, PredictPoses or NextBestView request"};
  Limit max_objects_per_snapshot{1000, "--max-snapshot-objects",
                                 "objects in one snapshot of a demonstration"};
  Limit max_snapshots_per_demonstration{100000, "--max-snapshots",
                                        "snapshots in one demonstration"};
  Limit max_relations{10000, "--max-relations", "relations in one Learn request"};
  Limit max_predicted_poses{100000, "--max-predicted-poses",
                            "predicted poses in one request, and a request's pose_budget"};
  Limit max_searched_views{10000, "--max-views", "views searched so far, sent with one request"};
  Limit max_map_side{10000, "--max-map-side", "cells along either side of an occupancy map"};
  Limit max_map_cells{25000000, "--max-map-cells", "cells of an occupancy map (width * height)"};
  Limit max_active_sessions{1000, "--max-sessions",
                            "active search sessions of one namespace (StartSearch beyond is "
                            "refused until one ends or expires)"};
  Limit environment_versions{5, "--environment-versions",
                             "versions kept of each environment (PutEnvironment deletes older "
                             "ones, but not one an active search session was started on)"};
  Limit max_unfinished_jobs{100, "--max-queued-jobs",
                            "learning jobs of one namespace queued or running (Learn beyond is "
                            "refused until one ends)"};
  int max_name_length = 128;
  int max_string_length = 256;
  int max_source_length = 4096;  // a demonstration's source: a file path, a note

  // The limits above that an operator can set, for the server's flags.
  std::vector<Limit*> Settable() {
    return {&max_objects_per_request,
            &max_objects_per_snapshot,
            &max_snapshots_per_demonstration,
            &max_relations,
            &max_predicted_poses,
            &max_searched_views,
            &max_map_side,
            &max_map_cells,
            &max_active_sessions,
            &max_unfinished_jobs,
            &environment_versions};
  }
};

// RESOURCE_EXHAUSTED "field: <count> <what> exceed the limit of <value> (<flag>)".
grpc::Status OverLimit(const std::string& field, long long count, const Limit& limit,
                       const std::string& what);
// RESOURCE_EXHAUSTED "field: more than <value> <what> exceed the limit of
// <value> (<flag>)": refused before all of them were counted.
grpc::Status OverLimitUncounted(const std::string& field, const Limit& limit,
                                const std::string& what);
// INVALID_ARGUMENT "field: message".
grpc::Status Invalid(const std::string& field, const std::string& message);
// A repeated field of a request message that validation refuses above
// `limit` elements whatever else the request holds, as the refusal names it
// (`field`'s name) and its elements (`what`). The gateway counts these while
// it reads a JSON body, and refuses one at the first element too many.
struct CountedField {
  const google::protobuf::FieldDescriptor* field;
  Limit limit;
  std::string_view what;
};
std::vector<CountedField> CountedFields(const Limits& limits);

// Coordinates are metres in a robot's world; larger ones are input errors,
// and squares of them overflow (learning made NaN relations of 1e308).
inline constexpr double kMaxCoordinate = 1e4;

// A pose with a position within ±kMaxCoordinate and a non-zero quaternion
// with components within ±kMaxCoordinate.
grpc::Status ValidatePose(const v1::Pose& pose, const std::string& field);

// `field` is the path of the checked value, e.g. "objects" or "batch.snapshots[3].objects".
// Free text (types, ids, sources, descriptions) ends up in terminals and
// logs: at most `max_length` bytes, no C0 or C1 control character (escape
// sequences, CR, LF) and no DEL. INVALID_ARGUMENT naming `field`.
grpc::Status ValidateText(const std::string& text, const std::string& field, int max_length);

grpc::Status ValidateObjects(
    const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects,
    const std::string& field, const Limit& max_objects, const Limits& limits);
grpc::Status ValidateName(const std::string& name, const std::string& field, const Limits& limits);
grpc::Status ValidateHeader(const v1::DemonstrationHeader& header, const Limits& limits);
// Each declared field finite, position_m in [0, 1] metres, angle_deg in [0, 90] degrees.
grpc::Status ValidateDetectorNoise(const v1::DetectorNoise& noise, const std::string& field);
grpc::Status ValidateParameters(const v1::RecognitionParameters& parameters,
                                const std::string& field);
grpc::Status ValidateLearn(const v1::LearnRequest& request, const Limits& limits);
grpc::Status ValidateRecognize(const v1::RecognizeRequest& request, const Limits& limits);
grpc::Status ValidateId(const std::string& id, const std::string& field, const Limits& limits);
// A listing's request: its name filter `filter` (empty: everything) is a
// valid name, and its page size is not negative.
grpc::Status ValidateListing(const std::string& filter, const std::string& field, int page_size,
                             const Limits& limits);
// A known role, a valid namespace name, a description within the string
// limit, a valid detector noise.
grpc::Status ValidateCreateToken(const v1::CreateTokenRequest& request, const Limits& limits);

}  // namespace sightline::requests
