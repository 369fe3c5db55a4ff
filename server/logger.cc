#include "server/logger.h"

#include <algorithm>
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

// A value of a text line: as it is when it is one plain word, else quoted
// with JSON escapes, so a newline or a terminal escape in a client's string
// cannot forge a line or repaint the operator's terminal.
std::string TextValue(const nlohmann::json& value) {
  if (!value.is_string())
    return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::string& text = value.get_ref<const std::string&>();
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u > 0x20 && u < 0x7f && c != '"' && c != '=' && c != '\\';
  });
  return plain ? text : value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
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
      line += " " + key + "=" + TextValue(value);
    }
  }
  std::lock_guard lock(mutex_);
  std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

}  // namespace sightline::server
