#pragma once
// The demonstration JSON file format (docs/formats.md) and the object
// database format, read into and written from API messages. Parsers check
// structure and types only; value checks (finite numbers, non-zero
// quaternions, ...) are the server's validation, so one place decides them.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sightline/v1/demonstration.pb.h"
#include "sightline/v1/types.pb.h"

namespace sightline::formats {

// A malformed input; what() names the JSON path, e.g.
// "scenes[0].snapshots[3].objects[1].orientation: expected 4 numbers".
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One scene category of a file, ready to upload: header + snapshots.
struct DemonstrationUpload {
  v1::DemonstrationHeader header;
  std::vector<v1::Snapshot> snapshots;
};

// Parses a demonstration file: either {"scenes": [...]} with one or more
// categories, or a single scene {"category": ..., "snapshots": [...]}.
std::vector<DemonstrationUpload> ParseDemonstrationJson(std::string_view text);

// Writes the {"scenes": [...]} form; ParseDemonstrationJson reads it back
// unchanged.
std::string WriteDemonstrationJson(const std::vector<DemonstrationUpload>& scenes);

// Parses ../shared/data/env/object_database.json style files into one entry
// per object type (symmetry from "rotation_invariant": axial about local Y;
// normals from the type's own "<Type>.nv.txt" list, docs/formats.md §5).
std::vector<v1::ObjectType> ParseObjectDatabaseJson(std::string_view text);

// Parses a recognition query file: {"objects": [...]} with objects as in a
// snapshot. Returns the objects.
std::vector<v1::ObjectObservation> ParseObjectsJson(std::string_view text);

}  // namespace sightline::formats
