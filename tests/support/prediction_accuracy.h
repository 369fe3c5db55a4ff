#pragma once
// How well pose prediction finds an object taken out of a demonstrated
// scene: the measure of the active-search issue, shared by its acceptance
// test and its benchmark. Every `stride`-th snapshot, each object removed in
// turn; recognition on the rest, prediction from its best instances.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/pose_prediction/pose_predictor.h"
#include "core/scene_recognizer.h"
#include "core/symmetry.h"

namespace sightline::testing {

struct PredictionCase {
  int snapshot = 0;
  int removed = 0;              // index into the snapshot's objects
  int poses = 0;                // predictions of the removed object
  bool hit = false;             // one within the position and angle bounds
  double closest_m = INFINITY;  // the closest prediction, by position
  double median_m = INFINITY;   // over all predictions of the removed object
  bool only_missing = true;     // no prediction for an object still there
  double milliseconds = 0.0;    // prediction alone, recognition excluded
};

struct PredictionAccuracy {
  std::vector<PredictionCase> cases;

  double HitRate() const {
    if (cases.empty()) return 0.0;
    const auto hits =
        std::count_if(cases.begin(), cases.end(), [](const PredictionCase& c) { return c.hit; });
    return static_cast<double>(hits) / static_cast<double>(cases.size());
  }
  // The median of the per-case medians (the original's figure).
  double MedianOfMedians() const {
    std::vector<double> medians;
    for (const PredictionCase& c : cases) medians.push_back(c.median_m);
    return Median(medians);
  }
  double MedianMilliseconds() const {
    std::vector<double> ms;
    for (const PredictionCase& c : cases) ms.push_back(c.milliseconds);
    return Median(ms);
  }

  static double Median(std::vector<double> values) {
    if (values.empty()) return INFINITY;
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  }
};

inline PredictionAccuracy MeasurePredictionAccuracy(const core::SceneRecognizer& recognizer,
                                                    const std::vector<core::Snapshot>& snapshots,
                                                    int stride,
                                                    const core::PredictionOptions& options,
                                                    double max_distance_m = 0.05,
                                                    double max_angle_deg = 15.0) {
  const core::SceneModel& model = recognizer.model();
  core::RecognitionOptions recognition;
  recognition.max_instances = 3;
  PredictionAccuracy accuracy;
  for (size_t s = 0; s < snapshots.size(); s += stride) {
    const std::vector<core::ObjectObservation>& objects = snapshots[s].objects;
    for (size_t r = 0; r < objects.size(); ++r) {
      const core::ObjectObservation& truth = objects[r];
      std::vector<core::ObjectObservation> found = objects;
      found.erase(found.begin() + static_cast<long>(r));
      std::vector<core::PredictionSource> sources;
      for (core::SceneInstance& instance : recognizer.Recognize(found, recognition))
        sources.push_back({&model, std::move(instance)});
      const auto start = std::chrono::steady_clock::now();
      const std::vector<core::PredictedPose> poses = core::PredictPoses(sources, found, options);
      const auto stop = std::chrono::steady_clock::now();

      PredictionCase c;
      c.snapshot = static_cast<int>(s);
      c.removed = static_cast<int>(r);
      c.milliseconds = std::chrono::duration<double, std::milli>(stop - start).count();
      const auto slot = std::find_if(
          model.objects.begin(), model.objects.end(),
          [&](const core::SceneObject& o) { return o.type == truth.type && o.id == truth.id; });
      const core::ObjectSymmetry symmetry =
          slot == model.objects.end() ? core::ObjectSymmetry{} : slot->symmetry;
      std::vector<double> distances;
      for (const core::PredictedPose& p : poses) {
        if (p.type != truth.type || p.id != truth.id) {
          c.only_missing = c.only_missing && std::none_of(found.begin(), found.end(), [&](auto& o) {
                             return o.type == p.type && o.id == p.id;
                           });
          continue;
        }
        const double d = (p.T_world_object.translation() - truth.pose.translation()).norm();
        distances.push_back(d);
        c.closest_m = std::min(c.closest_m, d);
        if (d <= max_distance_m &&
            core::OrientationDeviationDeg(p.T_world_object.linear(), truth.pose.linear(),
                                          symmetry) <= max_angle_deg)
          c.hit = true;
      }
      c.poses = static_cast<int>(distances.size());
      c.median_m = PredictionAccuracy::Median(distances);
      accuracy.cases.push_back(c);
    }
  }
  return accuracy;
}

}  // namespace sightline::testing
