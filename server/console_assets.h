#pragma once
// The web console's files (console/), compiled into sightlined by
// console/embed_assets.cmake, so a server serves its console without any
// file beside the binary and always the console of its own API.

#include <span>
#include <string_view>

namespace sightline::server {

struct ConsoleAsset {
  std::string_view path;          // as requested, e.g. "/console/app.js"
  std::string_view content_type;  // the Content-Type header
  std::string_view etag;          // quoted, from the file's SHA-256
  std::string_view body;
};

// Every embedded file, index.html among them.
std::span<const ConsoleAsset> ConsoleAssets();

}  // namespace sightline::server
