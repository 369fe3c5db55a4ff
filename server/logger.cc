#include "server/logger.h"

#include <chrono>
#include <cstdio>
#include <ctime>

namespace sightline::server {
namespace {

std::string Timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char buffer[80];  // room for any int fields, so -Wformat-truncation (-Werror) is satisfied
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>(millis));
  return buffer;
}

}  // namespace

void Logger::Info(std::string_view event, nlohmann::json fields) {
  Write("info", event, std::move(fields));
}
void Logger::Warn(std::string_view event, nlohmann::json fields) {
  Write("warn", event, std::move(fields));
}
void Logger::Error(std::string_view event, nlohmann::json fields) {
  Write("error", event, std::move(fields));
}

void Logger::Write(std::string_view level, std::string_view event, nlohmann::json fields) {
  std::string line;
  if (format_ == Format::kJson) {
    nlohmann::json record = {{"ts", Timestamp()}, {"level", level}, {"event", event}};
    for (auto& [key, value] : fields.items()) record[key] = value;
    line = record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  } else {
    line = Timestamp() + " " + std::string(level) + " " + std::string(event);
    for (auto& [key, value] : fields.items()) {
      line += " " + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
    }
  }
  std::lock_guard lock(mutex_);
  std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace sightline::server
