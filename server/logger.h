#pragma once
// Structured logs: one JSON object per line (on stderr) (or key=value text for
// people at a terminal), so log shippers need no parsing rules.

#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace sightline::server {

class Logger {
 public:
  enum class Format { kJson, kText };
  // Writes to `out` (not owned; stderr for sightlined, a file for a server
  // run inside a test).
  explicit Logger(Format format = Format::kJson, std::FILE* out = stderr)
      : format_(format), out_(out) {}

  void Info(std::string_view event, nlohmann::json fields = nlohmann::json::object());
  void Warn(std::string_view event, nlohmann::json fields = nlohmann::json::object());
  void Error(std::string_view event, nlohmann::json fields = nlohmann::json::object());

 private:
  void Write(std::string_view level, std::string_view event, nlohmann::json fields);

  Format format_;
  std::FILE* out_;
  std::mutex mutex_;
};

}  // namespace sightline::server
