// libFuzzer target: every input goes to all five JSON parsers of formats/
// (demonstration, recognition query, object database, predicted poses,
// occupancy map). Each must return a value or throw formats::FormatError;
// any other exception escapes and aborts, as do sanitizer reports. A parsed
// demonstration must also survive WriteDemonstrationJson and read back
// unchanged, as demonstration_file.h promises.

#include <google/protobuf/util/message_differencer.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "formats/demonstration_file.h"
#include "formats/occupancy_map_file.h"
#include "formats/predicted_poses_file.h"

namespace {

using sightline::formats::DemonstrationUpload;
using sightline::formats::FormatError;

bool SameUploads(const std::vector<DemonstrationUpload>& a,
                 const std::vector<DemonstrationUpload>& b) {
  using google::protobuf::util::MessageDifferencer;
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!MessageDifferencer::Equals(a[i].header, b[i].header)) return false;
    if (a[i].snapshots.size() != b[i].snapshots.size()) return false;
    for (std::size_t s = 0; s < a[i].snapshots.size(); ++s) {
      if (!MessageDifferencer::Equals(a[i].snapshots[s], b[i].snapshots[s])) return false;
    }
  }
  return true;
}

void RoundTripDemonstration(std::string_view text) {
  std::vector<DemonstrationUpload> parsed;
  try {
    parsed = sightline::formats::ParseDemonstrationJson(text);
  } catch (const FormatError&) {
    return;
  }
  std::string written;
  try {
    written = sightline::formats::WriteDemonstrationJson(parsed);
  } catch (const FormatError&) {
    return;  // documented: numbers JSON cannot hold, strings that are not UTF-8
  }
  // Not FormatError-guarded: a file we wrote must read back.
  if (!SameUploads(parsed, sightline::formats::ParseDemonstrationJson(written))) std::abort();
}

template <typename Parse>
void ExpectValueOrFormatError(Parse parse, std::string_view text) {
  try {
    parse(text);
  } catch (const FormatError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  RoundTripDemonstration(text);
  ExpectValueOrFormatError(sightline::formats::ParseObjectsJson, text);
  ExpectValueOrFormatError(sightline::formats::ParseObjectDatabaseJson, text);
  ExpectValueOrFormatError(sightline::formats::ParsePredictedPosesJson, text);
  ExpectValueOrFormatError(sightline::formats::ParseOccupancyMapJson, text);
  return 0;
}
