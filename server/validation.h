#pragma once
// Request validation: every RPC checks its input here before anything else
// runs, and answers INVALID_ARGUMENT (or RESOURCE_EXHAUSTED for oversized
// input) with a message that starts with the offending field's path.

#include <grpcpp/support/status.h>

#include <string>

#include "google/protobuf/repeated_ptr_field.h"
#include "sightline/v1/admin.pb.h"
#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/model.pb.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::server {

struct Limits {
  int max_objects_per_request = 10000;
  int max_objects_per_snapshot = 1000;
  int max_snapshots_per_demonstration = 100000;
  int max_name_length = 128;
  int max_string_length = 256;
  int max_relations = 10000;
  int max_predicted_poses = 100000;
  int max_searched_views = 10000;
  int max_map_side = 10000;            // cells
  long long max_map_cells = 25000000;  // width * height
};

// INVALID_ARGUMENT "field: message".
grpc::Status Invalid(const std::string& field, const std::string& message);
// A pose with a finite position and a finite, non-zero quaternion.
grpc::Status ValidatePose(const v1::Pose& pose, const std::string& field);

// `field` is the path of the checked value, e.g. "objects" or "batch.snapshots[3].objects".
grpc::Status ValidateObjects(
    const google::protobuf::RepeatedPtrField<v1::ObjectObservation>& objects,
    const std::string& field, int max_objects, const Limits& limits);
grpc::Status ValidateName(const std::string& name, const std::string& field, const Limits& limits);
grpc::Status ValidateHeader(const v1::DemonstrationHeader& header, const Limits& limits);
grpc::Status ValidateParameters(const v1::RecognitionParameters& parameters,
                                const std::string& field);
grpc::Status ValidateLearn(const v1::LearnRequest& request, const Limits& limits);
grpc::Status ValidateRecognize(const v1::RecognizeRequest& request, const Limits& limits);
grpc::Status ValidateId(const std::string& id, const std::string& field, const Limits& limits);
// A known role, a valid namespace name, a description within the string limit.
grpc::Status ValidateCreateToken(const v1::CreateTokenRequest& request, const Limits& limits);

}  // namespace sightline::server
