#pragma once
// The environment of the example world (examples/README.md): a kitchen with
// the dining table and the counter the example scenes were demonstrated on,
// written as the files sightline-sim reads (docs/sim.md, "World files").

#include <filesystem>
#include <vector>

#include "sightline/v1/types.pb.h"

namespace sightline::examples {

// Writes lab_map.json, lab_furniture_boxes.json, object_bounding_boxes.json,
// object_database.json and robot_camera_params.json into `dir`. `types`:
// every example type with its symmetry (each needs a shape here);
// `world_objects`: the world file's objects, each of which must stand on the
// table or the counter, so that map and world cannot drift apart.
void WriteKitchenEnvironment(const std::filesystem::path& dir,
                             const std::vector<v1::ObjectType>& types,
                             const std::vector<v1::ObjectObservation>& world_objects);

}  // namespace sightline::examples
