// Log lines a client's strings cannot forge (hostile clients, item 10).
#include "server/logger.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace sightline::server {
namespace {

std::string Written(Logger::Format format, const nlohmann::json& fields) {
  char* buffer = nullptr;
  size_t size = 0;
  std::FILE* out = open_memstream(&buffer, &size);
  Logger(format, out).Info("rpc", fields);
  std::fclose(out);
  std::string text(buffer, size);
  std::free(buffer);
  return text;
}

TEST(Logger, TextLinesQuoteAndEscapeWhatIsNotOnePlainWord) {
  const std::string line =
      Written(Logger::Format::kText,
              {{"method", "Recognize"},
               {"error", "objects[0].type: Cup\n2026-12-19T00:00:00Z info forged \x1b[2J"},
               {"count", 3}});
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.find('\n'), line.size() - 1) << "one line: " << line;
  EXPECT_EQ(line.find('\x1b'), std::string::npos) << line;
  EXPECT_NE(line.find(" method=Recognize"), std::string::npos) << line;
  EXPECT_NE(
      line.find(R"(error="objects[0].type: Cup\n2026-12-19T00:00:00Z info forged \u001b[2J")"),
      std::string::npos)
      << line;
  EXPECT_NE(line.find(" count=3"), std::string::npos) << line;
}

TEST(Logger, JsonLinesEscapeControlCharacters) {
  const std::string line = Written(Logger::Format::kJson, {{"error", "a\nb\x1b"}});
  EXPECT_EQ(line.find('\n'), line.size() - 1) << line;
  const auto record = nlohmann::json::parse(line);
  EXPECT_EQ(record["error"], "a\nb\x1b");
}

}  // namespace
}  // namespace sightline::server
