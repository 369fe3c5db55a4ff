// The framing of chunked bodies (RFC 9112 §7.1), checked as they are read.
#include "server/http_chunks.h"

#include <gtest/gtest.h>

#include <string>

namespace sightline::server {
namespace {

// Fed whole and a byte at a time, which must agree; the error, or "" if
// the body was accepted (and complete when `complete`).
std::string ErrorOf(std::string_view body, bool* complete = nullptr) {
  ChunkFraming whole;
  const bool whole_ok = whole.Feed(body);
  ChunkFraming bytes;
  bool bytes_ok = true;
  for (const char c : body) bytes_ok = bytes.Feed({&c, 1}) && bytes_ok;
  EXPECT_EQ(whole_ok, bytes_ok) << body;
  EXPECT_EQ(whole.error(), bytes.error()) << body;
  EXPECT_EQ(whole.done(), bytes.done()) << body;
  if (complete != nullptr) *complete = whole.done();
  return whole.error();
}

TEST(HttpChunks, WellFramedBodiesAreAccepted) {
  for (const char* body :
       {"2\r\n{}\r\n0\r\n\r\n", "A\r\n0123456789\r\n0\r\n\r\n", "a\r\n0123456789\r\n0\r\n\r\n",
        "2;name=value\r\n{}\r\n0;last\r\n\r\n", "2 ;a=\"b c\"\r\n{}\r\n0\r\n\r\n",
        "2\r\n{}\r\n0\r\nX-Checksum: 1\r\nX-Other:\tb\r\n\r\n", "0002\r\n{}\r\n000\r\n\r\n",
        "1\r\n\n\r\n1\r\n\r\r\n0\r\n\r\n", "0\r\n\r\n"}) {
    bool complete = false;
    EXPECT_EQ(ErrorOf(body, &complete), "") << body;
    EXPECT_TRUE(complete) << body;
  }
}

TEST(HttpChunks, APartialBodyIsNotYetDone) {
  bool complete = true;
  EXPECT_EQ(ErrorOf("2\r\n{}\r\n", &complete), "");
  EXPECT_FALSE(complete);
  EXPECT_EQ(ErrorOf("2\r\n{}\r\n0\r\n", &complete), "");
  EXPECT_FALSE(complete);
}

TEST(HttpChunks, WhatFollowsTheBodyIsNotLookedAt) {
  ChunkFraming framing;
  EXPECT_TRUE(framing.Feed("0\r\n\r\nGET / HTTP/1.1\nanything\r"));
  EXPECT_TRUE(framing.done());
  EXPECT_TRUE(framing.Feed("\n\n"));
}

TEST(HttpChunks, BareLfLineEndsAreRefused) {
  EXPECT_EQ(ErrorOf("2\n{}\r\n0\r\n\r\n"), "chunk-size line: ends in a bare LF, not CRLF");
  EXPECT_EQ(ErrorOf("2;x=y\n{}\r\n0\r\n\r\n"), "chunk-size line: ends in a bare LF, not CRLF");
  EXPECT_EQ(ErrorOf("2\r\n{}\n0\r\n\r\n"), "chunk data: followed by a bare LF, not CRLF");
  EXPECT_EQ(ErrorOf("2\r\n{}\r\n0\n\r\n"), "chunk-size line: ends in a bare LF, not CRLF");
  EXPECT_EQ(ErrorOf("2\r\n{}\r\n0\r\n\n"), "trailer: ends in a bare LF, not CRLF");
  EXPECT_EQ(ErrorOf("0\r\nX-T: 1\n\r\n"), "trailer: ends in a bare LF, not CRLF");
}

TEST(HttpChunks, BareCrsAreRefused) {
  EXPECT_EQ(ErrorOf("2\r{}\r\n"), "chunk-size line: a bare CR, not followed by LF");
  EXPECT_EQ(ErrorOf("2\r\n{}\rX"), "chunk data: followed by a bare CR, not CRLF");
  EXPECT_EQ(ErrorOf("0\r\nX-T: 1\rX\r\n\r\n"), "trailer: a bare CR, not followed by LF");
}

TEST(HttpChunks, DataLongerThanItsSizeIsRefused) {
  EXPECT_EQ(ErrorOf("2\r\n{}}\r\n0\r\n\r\n"),
            "chunk data: longer than its size, or not followed by CRLF");
}

TEST(HttpChunks, SizesAreHexNumbersAlone) {
  for (const char* body : {"\r\n", " 2\r\n", "-1\r\n", "+2\r\n", "g\r\n", ";x\r\n"})
    EXPECT_NE(ErrorOf(body).find("where a hex digit starts the line"), std::string::npos) << body;
  for (const char* body : {"0x2\r\n", "2x\r\n", "2 x\r\n", "2,3\r\n"})
    EXPECT_NE(ErrorOf(body).find("after the size, where only a ';' extension may follow"),
              std::string::npos)
        << body;
  EXPECT_EQ(ErrorOf("ffffffffffffffff\r\n"), "");
  EXPECT_EQ(ErrorOf("10000000000000000\r\n"), "chunk size: does not fit in 64 bits");
}

TEST(HttpChunks, ControlCharactersInExtensionsAndTrailersAreRefused) {
  EXPECT_EQ(ErrorOf(std::string("2;a\0b\r\n", 7)),
            "chunk-size line: control character 0x00 in an extension");
  EXPECT_EQ(ErrorOf("2;a\x7f\r\n"), "chunk-size line: control character 0x7F in an extension");
  EXPECT_EQ(ErrorOf("0\r\nX-T: \x1b[2J\r\n\r\n"), "trailer: control character 0x1B");
}

TEST(HttpChunks, LinesAndTrailersAreBounded) {
  EXPECT_EQ(ErrorOf("2;" + std::string(ChunkFraming::kMaxLine - 4, 'x') + "\r\n"), "");
  EXPECT_EQ(ErrorOf("2;" + std::string(ChunkFraming::kMaxLine, 'x') + "\r\n"),
            "chunk-size or trailer line: longer than 4096 bytes");
  std::string trailers = "0\r\n";
  while (trailers.size() < 2 * ChunkFraming::kMaxTrailers) trailers += "X-T: 1\r\n";
  EXPECT_EQ(ErrorOf(trailers), "trailers: longer than 65536 bytes");
}

TEST(HttpChunks, OnceBrokenEveryFeedFails) {
  ChunkFraming framing;
  EXPECT_FALSE(framing.Feed("2\n"));
  EXPECT_FALSE(framing.Feed("{}\r\n0\r\n\r\n"));
  EXPECT_FALSE(framing.done());
  EXPECT_EQ(framing.error(), "chunk-size line: ends in a bare LF, not CRLF");
}

}  // namespace
}  // namespace sightline::server
