// The strict reading of a request's head (RFC 9112) that keeps httplib's
// lenient parser from framing a request otherwise than a proxy in front.
#include "server/http_head.h"

#include <gtest/gtest.h>

#include <string>

namespace sightline::server {
namespace {

::testing::AssertionResult Accepted(std::string_view head) {
  const auto refusal = CheckHead(head);
  if (refusal) return ::testing::AssertionFailure() << "refused: " << *refusal;
  return ::testing::AssertionSuccess();
}

// Refused, for a reason that contains `named`.
::testing::AssertionResult Refused(std::string_view head, std::string_view named) {
  const auto refusal = CheckHead(head);
  if (!refusal) return ::testing::AssertionFailure() << "accepted";
  if (refusal->find(named) == std::string::npos)
    return ::testing::AssertionFailure()
           << "refused as '" << *refusal << "', not naming '" << named << "'";
  return ::testing::AssertionSuccess() << *refusal;
}

// All of a literal, NULs too.
template <size_t N>
std::string Bytes(const char (&text)[N]) {
  return std::string(text, N - 1);
}

// A GET of /healthz on HTTP/1.1 with these header lines.
std::string Get(std::string_view lines) {
  return "GET /healthz HTTP/1.1\r\n" + std::string(lines) + "\r\n";
}

TEST(HttpHead, WhatClientsSendIsAccepted) {
  // curl 7.88
  EXPECT_TRUE(
      Accepted("POST /v1/ModelService/ListModels HTTP/1.1\r\nHost: 127.0.0.1:8080\r\n"
               "User-Agent: curl/7.88.1\r\nAccept: */*\r\nContent-Type: application/json\r\n"
               "Content-Length: 2\r\n\r\n"));
  // Firefox loading a console file from an IPv6 loopback address
  EXPECT_TRUE(Accepted(
      "GET /console/app.js HTTP/1.1\r\nHost: [::1]:8080\r\n"
      "User-Agent: Mozilla/5.0 (X11; Linux x86_64; rv:109.0) Gecko/20100101 Firefox/115.0\r\n"
      "Accept: */*\r\nAccept-Language: en-US,en;q=0.5\r\nAccept-Encoding: gzip, deflate, br\r\n"
      "Referer: http://[::1]:8080/\r\nConnection: keep-alive\r\nSec-Fetch-Dest: script\r\n"
      "Sec-Fetch-Mode: cors\r\nSec-Fetch-Site: same-origin\r\nIf-None-Match: \"5f0c2a9d\"\r\n"
      "Cache-Control: max-age=0\r\n\r\n"));
  // Chrome posting from the console
  EXPECT_TRUE(Accepted(
      "POST /v1/RecognitionService/Recognize HTTP/1.1\r\nHost: localhost:8080\r\n"
      "Connection: keep-alive\r\nContent-Length: 17\r\n"
      "sec-ch-ua: \"Chromium\";v=\"116\", \"Not)A;Brand\";v=\"24\"\r\n"
      "Authorization: Bearer sl_0123456789abcdef_0123\r\ncontent-type: application/json\r\n"
      "Origin: http://localhost:8080\r\nsec-fetch-site: same-origin\r\n\r\n"));
  // Python requests, with a chunked body (a generator)
  EXPECT_TRUE(Accepted(
      "POST /v1/ModelService/Learn HTTP/1.1\r\nHost: sightline.lab:8080\r\n"
      "User-Agent: python-requests/2.28.1\r\nAccept-Encoding: gzip, deflate\r\nAccept: */*\r\n"
      "Connection: keep-alive\r\nContent-Type: application/json\r\n"
      "Transfer-Encoding: chunked\r\n\r\n"));
  // HTTP/1.0 needs no Host
  EXPECT_TRUE(Accepted("GET /healthz HTTP/1.0\r\n\r\n"));
  EXPECT_TRUE(Accepted("GET /healthz HTTP/1.0\r\nHost: 10.0.0.7\r\n\r\n"));
}

TEST(HttpHead, ValuesMayHoldTabsSpacesAndNonAscii) {
  EXPECT_TRUE(Accepted(Get("Host: 127.0.0.1\r\nX-Note:\ta\tb \t \r\n")));
  EXPECT_TRUE(Accepted(Get("Host: 127.0.0.1\r\nX-Note:   a   b   \r\n")));
  EXPECT_TRUE(Accepted(Get("Host: 127.0.0.1\r\nX-Empty:\r\nX-Blank: \r\n")));
  EXPECT_TRUE(Accepted(Get("Host: 127.0.0.1\r\nX-Name: caf\xc3\xa9\r\n")));
  EXPECT_TRUE(
      Accepted(Get("Host: 127.0.0.1\r\nX-Odd: a:b;c=\"d e\", (f) [g] {h} <i> ~!@#$%^&*\r\n")));
}

TEST(HttpHead, HostsWithPortsAndIpv6LiteralsAreAccepted) {
  for (const char* host : {"127.0.0.1", "127.0.0.1:8080", "localhost", "sightline.lab:443", "[::1]",
                           "[::1]:8080", "[fe80::1%25eth0]:80", "xn--caf-dma.example", ""})
    EXPECT_TRUE(Accepted(Get(std::string("Host: ") + host + "\r\n"))) << host;
  EXPECT_TRUE(Accepted(Get("host: 127.0.0.1\r\n")));
}

TEST(HttpHead, TargetsInEveryFormAreAccepted) {
  for (const char* line :
       {"GET /console/?a=b&c=%20d#e HTTP/1.1", "GET http://127.0.0.1:8080/healthz HTTP/1.1",
        "OPTIONS * HTTP/1.1", "CONNECT 127.0.0.1:8080 HTTP/1.1", "PROPFIND /a HTTP/1.1"})
    EXPECT_TRUE(Accepted(std::string(line) + "\r\nHost: 127.0.0.1\r\n\r\n")) << line;
}

TEST(HttpHead, WhitespaceBeforeTheColonIsRefused) {
  EXPECT_TRUE(
      Refused(Get("Host: x\r\nTransfer-Encoding : chunked\r\n"),
              "line 3: whitespace between the field name 'Transfer-Encoding' and its colon"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nTransfer-Encoding\t: chunked\r\n"), "'Transfer-Encoding'"));
  EXPECT_TRUE(Refused(Get("Content-Length   : 5\r\nHost: x\r\n"), "line 2: whitespace"));
  EXPECT_TRUE(Refused(Get("Host : x\r\n"), "'Host'"));
}

TEST(HttpHead, FoldedLinesAreRefused) {
  EXPECT_TRUE(
      Refused(Get("Host: x\r\nX-Note: a\r\n b\r\n"), "line 4: starts with whitespace (obs-fold)"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX-Note: a\r\n\tTransfer-Encoding: chunked\r\n"), "obs-fold"));
  // Whitespace before the first header: a lenient parser reads a header
  // named " Host", or folds it into the request line.
  EXPECT_TRUE(Refused(Get(" Host: x\r\n"), "line 2: starts with whitespace"));
}

TEST(HttpHead, BareCrAndBareLfAreRefused) {
  EXPECT_TRUE(
      Refused(Get("Host: x\r\nX-Note: a\rTransfer-Encoding: chunked\r\n"), "line 3: a bare CR"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX-Note: a\r\r\n"), "line 3: a bare CR"));
  EXPECT_TRUE(Refused(Get("Host: x\rX-Note: a\r\n"), "line 2: a bare CR"));
  EXPECT_TRUE(Refused("GET /\r HTTP/1.1\r\nHost: x\r\n\r\n", "line 1: a bare CR"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nTransfer-Encoding: chunked\n"), "line 3: ends in a bare LF"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\nHost: x\r\n\r\n", "line 1: ends in a bare LF"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\r\nHost: x\r\n\n", "line 3: ends in a bare LF"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\nHost: x\n\n", "line 1: ends in a bare LF"));
}

TEST(HttpHead, ControlCharactersInValuesAreRefused) {
  for (int c = 0; c < 0x20; ++c) {
    if (c == '\t' || c == '\r' || c == '\n') continue;
    const std::string head =
        Get("Host: x\r\nX-Note: a" + std::string(1, static_cast<char>(c)) + "b\r\n");
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", c);
    EXPECT_TRUE(Refused(
        head, std::string("line 3: control character ") + hex + " in the value of 'X-Note'"))
        << c;
  }
  EXPECT_TRUE(Refused(Get("Host: x\r\nX-Note: a\x7f\r\n"), "control character 0x7F"));
  EXPECT_TRUE(Refused(Get(Bytes("Host: x\0y\r\n")), "control character 0x00"));
  EXPECT_TRUE(Refused(Bytes("GET /\0 HTTP/1.1\r\nHost: x\r\n\r\n"),
                      "request line: control character 0x00"));
}

TEST(HttpHead, HostIsThereOnceOnHttp11AndAtMostOnceOnHttp10) {
  EXPECT_TRUE(Refused(Get("Host: 127.0.0.1\r\nHost: evil.example\r\n"), "Host: 2 of them"));
  EXPECT_TRUE(Refused(Get("Host: a\r\nX-Note: b\r\nhost: a\r\n"), "Host: 2 of them"));
  EXPECT_TRUE(Refused("GET / HTTP/1.0\r\nHost: a\r\nHOST: b\r\n\r\n", "Host: 2 of them"));
  EXPECT_TRUE(Refused(Get(""), "Host: missing"));
  EXPECT_TRUE(Refused(Get("X-Host: a\r\n"), "Host: missing"));
  for (const char* host : {"a b", "user@127.0.0.1", "a/b", "a\"b", "a\\b", "a{b}"})
    EXPECT_TRUE(Refused(Get(std::string("Host: ") + host + "\r\n"), "is not a host[:port]"))
        << host;
}

TEST(HttpHead, TransferEncodingOnHttp10IsRefused) {
  EXPECT_TRUE(
      Refused("POST /v1/ModelService/ListModels HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n",
              "Transfer-Encoding: not allowed on an HTTP/1.0 request"));
  EXPECT_TRUE(
      Refused("POST / HTTP/1.0\r\nHost: a\r\ntransfer-encoding: identity\r\n\r\n", "HTTP/1.0"));
  EXPECT_TRUE(Accepted("POST / HTTP/1.0\r\nContent-Length: 2\r\n\r\n"));
}

TEST(HttpHead, FieldNamesAreTokens) {
  EXPECT_TRUE(Refused(Get("Host: x\r\nX(Note): a\r\n"), "line 3: the field name has 0x28"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX Note: a\r\n"), "has 0x20, not a token character"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX\"Note: a\r\n"), "0x22"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX/Note: a\r\n"), "0x2F"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX-N\xc3\xa9: a\r\n"), "0xC3"));
  EXPECT_TRUE(Refused(Get("Host: x\r\n: a\r\n"), "line 3: no field name"));
  EXPECT_TRUE(Refused(Get("Host: x\r\nX-Note\r\n"), "line 3: not a header field (no colon)"));
  EXPECT_TRUE(Accepted(Get("Host: x\r\nX-!#$%&'*+-.^_`|~09az: a\r\n")));
}

TEST(HttpHead, RequestLinesAreMethodTargetVersion) {
  for (const char* line : {"GET /", "GET", "GET / HTTP/1.1 x", "GET  / HTTP/1.1", " GET / HTTP/1.1",
                           "GET / HTTP/1.1 ", "GET /  HTTP/1.1", "GET  HTTP/1.1", " / HTTP/1.1"})
    EXPECT_TRUE(Refused(std::string(line) + "\r\nHost: x\r\n\r\n",
                        "request line: not METHOD TARGET VERSION apart by single spaces"))
        << line;
  EXPECT_TRUE(Refused("\r\nGET / HTTP/1.1\r\nHost: x\r\n\r\n", "request line: empty"));
  EXPECT_TRUE(
      Refused("GET\t/ HTTP/1.1\r\nHost: x\r\n\r\n", "request line: control character 0x09"));
  EXPECT_TRUE(
      Refused("G(T / HTTP/1.1\r\nHost: x\r\n\r\n", "request line: the method is not a token"));
  EXPECT_TRUE(Refused("GET /caf\xc3\xa9 HTTP/1.1\r\nHost: x\r\n\r\n", "outside ASCII (0xC3)"));
  for (const char* version :
       {"HTTP/1.2", "HTTP/2.0", "http/1.1", "HTTP/1.10", "HTTP/1", "HTTP/0.9"})
    EXPECT_TRUE(
        Refused("GET / " + std::string(version) + "\r\nHost: x\r\n\r\n",
                "request line: version '" + std::string(version) + "' is not HTTP/1.0 or HTTP/1.1"))
        << version;
}

TEST(HttpHead, BodyFramingValuesReadAsSent) {
  // httplib URL-decodes values: "%35" would frame a body of 5 bytes.
  EXPECT_TRUE(Refused(Get("Host: x\r\nContent-Length: %35\r\n"), "Content-Length '%35' is not"));
  for (const char* length : {"", "+5", "-1", "5 5", "0x5", "5,5", "five"})
    EXPECT_TRUE(Refused(Get(std::string("Host: x\r\nContent-Length: ") + length + "\r\n"),
                        "line 3: Content-Length"))
        << length;
  EXPECT_TRUE(Accepted(Get("Host: x\r\nContent-Length:  007 \r\n")));
  EXPECT_TRUE(Refused(Get("Host: x\r\nTransfer-Encoding: %63hunked\r\n"), "has a '%'"));
}

TEST(HttpHead, AHeadIsOneHeadEndedByAnEmptyLine) {
  EXPECT_TRUE(Refused("", "no empty line ends the head"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\r\nHost: x\r\n", "no empty line ends the head"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\r\nHost: x", "line 2: no line end"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\r\nHost: x\r\n\r\nGET", "line 3: the head goes on"));
  EXPECT_TRUE(Refused("GET / HTTP/1.1\r\n\r\nHost: x\r\n\r\n", "line 2: the head goes on"));
}

}  // namespace
}  // namespace sightline::server
