#pragma once
// Validation of the active-search requests (pose prediction, next-best-view,
// environments, search sessions), in the manner of requests/validation.h:
// INVALID_ARGUMENT or RESOURCE_EXHAUSTED with the offending field's path.

#include <grpcpp/support/status.h>

#include <string>

#include "requests/validation.h"
#include "sightline/v1/recognition.pb.h"
#include "sightline/v1/search.pb.h"

namespace sightline::requests {

grpc::Status ValidatePredictPoses(const v1::PredictPosesRequest& request, const Limits& limits);
grpc::Status ValidateNextBestView(const v1::NextBestViewRequest& request, const Limits& limits);
grpc::Status ValidateOccupancyMap(const v1::OccupancyMap& map, const std::string& field,
                                  const Limits& limits);
grpc::Status ValidateCamera(const v1::CameraModel& camera, const std::string& field);
grpc::Status ValidateRobotModel(const v1::RobotModel& robot, const std::string& field);
grpc::Status ValidateRobotState(const v1::RobotState& state, const std::string& field);
grpc::Status ValidateNbvParameters(const v1::NbvParameters& parameters, const std::string& field);
grpc::Status ValidateView(const v1::View& view, const std::string& field, const Limits& limits);
grpc::Status ValidateStartSearch(const v1::StartSearchRequest& request, const Limits& limits);
grpc::Status ValidateReportDetections(const v1::ReportDetectionsRequest& request,
                                      const Limits& limits);

}  // namespace sightline::requests
