// libFuzzer target: the first byte picks one of the request messages the
// server validates, the rest is parsed as that message in the protobuf wire
// format. The request then goes through the server's validation
// (requests/validation.h, requests/search_validation.h) and, only when that
// returns OK, through the convert/ calls its handler makes before core/
// runs, as the server does. Validation answers with a status; conversion
// must not fail. Any exception, crash or sanitizer report is a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "auth/token_secret.h"
#include "convert/occupancy_map_conversion.h"
#include "convert/proto_conversion.h"
#include "convert/search_conversion.h"
#include "requests/search_validation.h"
#include "requests/validation.h"

namespace {

namespace v1 = sightline::v1;
namespace convert = sightline::convert;
namespace requests = sightline::requests;

const requests::Limits kLimits;

// The conversions NextBestView, StartSearch and ReportDetections make of a
// view, and of the robot and camera they plan for.
void ConvertViews(const google::protobuf::RepeatedPtrField<v1::View>& views) {
  for (const v1::View& view : views) convert::ToCore(view);
}

void Recognize(const v1::RecognizeRequest& request) {
  if (!requests::ValidateRecognize(request, kLimits).ok()) return;
  convert::ToCore(request.objects());
  convert::ToCore(request.parameters());
}

void PredictPoses(const v1::PredictPosesRequest& request) {
  if (!requests::ValidatePredictPoses(request, kLimits).ok()) return;
  convert::ToCore(request.objects());
}

void NextBestView(const v1::NextBestViewRequest& request) {
  if (!requests::ValidateNextBestView(request, kLimits).ok()) return;
  sightline::core::NormalTable normals;
  convert::MergeNormals(request.object_types(), normals);
  for (const v1::PredictedPose& pose : request.poses()) convert::ToCore(pose);
  convert::ToCore(request.robot_model());
  convert::ToCore(request.camera());
  convert::ToCore(request.robot());
  convert::InvalidationAngleDeg(request.parameters());
  ConvertViews(request.searched_views());
  convert::ToCore(request.parameters());
}

// One message of the upload stream: the header or a batch of snapshots.
void UploadDemonstration(const v1::UploadDemonstrationRequest& request) {
  if (request.has_header()) {
    if (!requests::ValidateHeader(request.header(), kLimits).ok()) return;
    sightline::core::SymmetryTable symmetries;
    convert::MergeSymmetries(request.header().object_types(), symmetries);
    return;
  }
  const auto& snapshots = request.batch().snapshots();
  if (snapshots.size() > kLimits.max_snapshots_per_demonstration.value) return;
  for (int i = 0; i < snapshots.size(); ++i) {
    if (!requests::ValidateObjects(snapshots[i].objects(),
                                   "snapshots[" + std::to_string(i) + "].objects",
                                   kLimits.max_objects_per_snapshot, kLimits)
             .ok()) {
      return;
    }
  }
  for (const v1::Snapshot& snapshot : snapshots) convert::ToCore(snapshot);
}

void Learn(const v1::LearnRequest& request) {
  if (!requests::ValidateLearn(request, kLimits).ok()) return;
  sightline::core::SymmetryTable symmetries;
  convert::MergeSymmetries(request.object_types(), symmetries);
  convert::ToCore(request.parameters());
}

void PutEnvironment(const v1::PutEnvironmentRequest& request) {
  const v1::Environment& environment = request.environment();
  if (!requests::ValidateName(environment.name(), "environment.name", kLimits).ok()) return;
  if (!environment.has_map()) return;
  if (!requests::ValidateOccupancyMap(environment.map(), "environment.map", kLimits).ok()) return;
  convert::ToCore(environment.map());
}

void StartSearch(const v1::StartSearchRequest& request) {
  if (!requests::ValidateStartSearch(request, kLimits).ok()) return;
  convert::ToCore(request.objects());
  convert::ToCore(request.robot_model());
  convert::ToCore(request.camera());
  convert::ToCore(request.robot());
  convert::ToCore(request.parameters());
  ConvertViews(request.searched_views());
}

void ReportDetections(const v1::ReportDetectionsRequest& request) {
  if (!requests::ValidateReportDetections(request, kLimits).ok()) return;
  convert::ToCore(request.objects());
  convert::ToCore(request.view());
}

void NextView(const v1::NextViewRequest& request) {
  if (!requests::ValidateId(request.session_id(), "session_id", kLimits).ok()) return;
  if (request.has_robot() && !requests::ValidateRobotState(request.robot(), "robot").ok()) return;
  convert::ToCore(request.robot());
}

void CreateToken(const v1::CreateTokenRequest& request) {
  requests::ValidateCreateToken(request, kLimits);
}

// The bearer secret of an `authorization` header, checked as AccessControl
// checks it against a stored token.
void BearerSecret(const std::uint8_t* data, std::size_t size) {
  const std::string secret(reinterpret_cast<const char*>(data), size);
  const std::optional<sightline::auth::PresentedSecret> presented =
      sightline::auth::ParseSecret(secret);
  if (!presented.has_value()) return;
  sightline::auth::KeyMatches(presented->key, std::string(16, 's'), std::string(32, 'h'));
}

// Parses the bytes as a `Request` and hands it to `handle` if they parse.
template <typename Request>
void Run(void (*handle)(const Request&), const std::uint8_t* data, std::size_t size) {
  Request request;
  if (request.ParseFromArray(data, static_cast<int>(size))) handle(request);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t* message = data + 1;
  const std::size_t length = size - 1;
  // The selector wraps around, so every first byte picks a request type.
  switch (data[0] % 11) {
    case 0:
      Run(Recognize, message, length);
      break;
    case 1:
      Run(PredictPoses, message, length);
      break;
    case 2:
      Run(NextBestView, message, length);
      break;
    case 3:
      Run(UploadDemonstration, message, length);
      break;
    case 4:
      Run(Learn, message, length);
      break;
    case 5:
      Run(PutEnvironment, message, length);
      break;
    case 6:
      Run(StartSearch, message, length);
      break;
    case 7:
      Run(ReportDetections, message, length);
      break;
    case 8:
      Run(NextView, message, length);
      break;
    case 9:
      Run(CreateToken, message, length);
      break;
    case 10:
      BearerSecret(message, length);
      break;
  }
  return 0;
}
