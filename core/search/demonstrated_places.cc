#include "core/search/demonstrated_places.h"

#include <algorithm>
#include <map>
#include <utility>

namespace sightline::core {

std::vector<DemonstratedObject> DemonstratedObjects(const std::vector<Snapshot>& snapshots) {
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  std::vector<DemonstratedObject> objects;
  for (const Snapshot& snapshot : snapshots)
    for (const ObjectObservation& o : snapshot.objects) {
      const auto [it, added] = index.try_emplace({o.type, o.id}, objects.size());
      if (added) objects.push_back({o.type, o.id, {}});
      objects[it->second].poses.push_back(o.pose);
    }
  return objects;
}

std::vector<PredictedPose> DemonstratedPlaces(const std::vector<DemonstratedObject>& objects,
                                              const std::vector<ObjectObservation>& found,
                                              std::size_t budget) {
  std::vector<const DemonstratedObject*> missing;
  for (const DemonstratedObject& object : objects) {
    const bool seen = std::any_of(found.begin(), found.end(), [&](const ObjectObservation& f) {
      return f.type == object.type && (f.id.empty() || f.id == object.id);
    });
    if (!seen && !object.poses.empty()) missing.push_back(&object);
  }
  std::vector<PredictedPose> places;
  if (missing.empty() || budget == 0) return places;
  const std::size_t share = std::max<std::size_t>(1, budget / missing.size());
  for (const DemonstratedObject* object : missing) {
    const std::size_t n = std::min(share, object->poses.size());
    for (std::size_t k = 0; k < n; ++k) {
      // Even steps through the recording: a scene moved while demonstrated
      // leaves poses all along its way.
      const std::size_t i = k * object->poses.size() / n;
      places.push_back({object->type, object->id, object->poses[i], 1.0, -1});
    }
  }
  return places;
}

}  // namespace sightline::core
