#pragma once
// A crowded Recognize request for the gateway benchmarks: `count` objects
// copied from the snapshots of a demonstration file in turn, each pose moved
// by detector-like noise, every second object without an instance id (a
// class-only detector), the others with ids made unique.

#include <filesystem>
#include <random>
#include <string>

#include "formats/demonstration_file.h"
#include "sightline/v1/recognition.pb.h"
#include "tests/support/scene_data.h"

namespace sightline::bench {

inline v1::RecognizeRequest MakeCrowdRequest(const std::filesystem::path& file, int count) {
  v1::RecognizeRequest request;
  std::mt19937 random(7);
  std::normal_distribution<double> position_noise(0.0, 0.01);
  std::normal_distribution<double> orientation_noise(0.0, 0.02);
  const auto scenes = formats::ParseDemonstrationJson(testing::ReadFile(file));
  while (request.objects_size() < count) {
    for (const auto& scene : scenes) {
      for (const auto& snapshot : scene.snapshots) {
        for (const v1::ObjectObservation& original : snapshot.objects()) {
          if (request.objects_size() == count) return request;
          v1::ObjectObservation& object = *request.add_objects() = original;
          object.set_id(request.objects_size() % 2 == 0
                            ? ""
                            : original.id() + "." + std::to_string(request.objects_size()));
          v1::Vector3& p = *object.mutable_pose()->mutable_position();
          p.set_x(p.x() + position_noise(random));
          p.set_y(p.y() + position_noise(random));
          p.set_z(p.z() + position_noise(random));
          v1::Quaternion& q = *object.mutable_pose()->mutable_orientation();
          q.set_x(q.x() + orientation_noise(random));
          q.set_y(q.y() + orientation_noise(random));
          q.set_z(q.z() + orientation_noise(random));
        }
      }
    }
    if (request.objects_size() == 0) break;
  }
  return request;
}

}  // namespace sightline::bench
