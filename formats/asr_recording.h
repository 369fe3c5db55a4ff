#pragma once
// Importer for asr-ros scene recordings (SQLite files written by asr_lib_ism's
// recorder), both schema generations; see docs/formats.md.

#include <string>
#include <vector>

#include "formats/demonstration_file.h"

namespace sightline::formats {

// Reads every recorded pattern of the file as one demonstration. Throws
// FormatError if the file is not an asr-ros recording or is inconsistent.
std::vector<DemonstrationUpload> ImportAsrRecording(const std::string& path);

}  // namespace sightline::formats
