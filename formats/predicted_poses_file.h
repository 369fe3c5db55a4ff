#pragma once
// The predicted-poses file: {"poses": [...]}, each pose an object as in a
// snapshot ({"type", "id", "position", "orientation"}) with optional
// "weight" (default 1) and "category". `sightline predict --out` writes it,
// `sightline nbv --poses` reads it; the original's benchmark clouds
// (../shared/data/benchmarks/nbv_predicted_poses_*.json) have this form.

#include <string>
#include <string_view>
#include <vector>

#include "sightline/v1/recognition.pb.h"

namespace sightline::formats {

// Throws FormatError naming the JSON path of the first problem.
std::vector<v1::PredictedPose> ParsePredictedPosesJson(std::string_view text);

std::string PredictedPosesJson(const google::protobuf::RepeatedPtrField<v1::PredictedPose>& poses);

}  // namespace sightline::formats
