#include "core/search/detection_fusion.h"

#include <limits>

#include "core/symmetry.h"

namespace sightline::core {
namespace {

bool Near(const ObjectObservation& a, const ObjectObservation& b, const FusionOptions& options) {
  const auto symmetry = options.symmetries.find(a.type);
  return (a.pose.translation() - b.pose.translation()).norm() <= options.max_distance &&
         OrientationDeviationDeg(
             b.pose.linear(), a.pose.linear(),
             symmetry == options.symmetries.end() ? ObjectSymmetry{} : symmetry->second) <=
             options.max_angle_deg;
}

// Weighted mean of two poses; the quaternions are brought into one
// hemisphere so that the mean does not cancel out.
Eigen::Isometry3d Mean(const Eigen::Isometry3d& a, double wa, const Eigen::Isometry3d& b,
                       double wb) {
  const double t = wb / (wa + wb);
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  mean.translation() = (1.0 - t) * a.translation() + t * b.translation();
  mean.linear() = Eigen::Quaterniond(a.linear())
                      .slerp(t, Eigen::Quaterniond(b.linear()))
                      .normalized()
                      .toRotationMatrix();
  return mean;
}

}  // namespace

FusionResult FuseDetections(std::vector<ObjectObservation>& known,
                            const std::vector<ObjectObservation>& detections,
                            const FusionOptions& options) {
  FusionResult result;
  for (const ObjectObservation& detection : detections) {
    int match = -1;
    if (!detection.id.empty()) {
      for (size_t i = 0; i < known.size() && match < 0; ++i)
        if (known[i].type == detection.type && known[i].id == detection.id)
          match = static_cast<int>(i);
    } else {
      double best = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < known.size(); ++i) {
        if (known[i].type != detection.type || !Near(known[i], detection, options)) continue;
        const double d = (known[i].pose.translation() - detection.pose.translation()).norm();
        if (d < best) {
          best = d;
          match = static_cast<int>(i);
        }
      }
    }
    if (match < 0) {
      known.push_back(detection);
      ++result.new_objects;
      continue;
    }
    ObjectObservation& object = known[match];
    if (Near(object, detection, options)) {
      const double wa = std::max(object.confidence, 1e-6);
      const double wb = std::max(detection.confidence, 1e-6);
      object.pose = Mean(object.pose, wa, detection.pose, wb);
      object.confidence = std::max(object.confidence, detection.confidence);
      ++result.refined;
    } else {
      object.pose = detection.pose;
      object.confidence = detection.confidence;
      ++result.moved;
    }
  }
  return result;
}

}  // namespace sightline::core
