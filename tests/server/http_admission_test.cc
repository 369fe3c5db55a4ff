// What the HTTP gateway admits, from the request head alone.
#include "server/http_admission.h"

#include <gtest/gtest.h>

namespace sightline::server {
namespace {

httplib::Request Head(std::initializer_list<std::pair<std::string, std::string>> headers) {
  httplib::Request request;
  for (const auto& [name, value] : headers) request.headers.emplace(name, value);
  return request;
}

const AdmissionRules kRules{1000, true, {"sightline.lab"}};

int StatusOf(const httplib::Request& request, bool takes_body = true,
             const AdmissionRules& rules = kRules) {
  const auto refusal = Admit(request, takes_body, rules);
  return refusal ? refusal->http_status : 0;
}

TEST(HttpAdmission, AJsonPostOfTheServersOwnIsAdmitted) {
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1:8080"},
                           {"Content-Type", "application/json; charset=utf-8"},
                           {"Content-Length", "2"},
                           {"Origin", "http://127.0.0.1:8080"}})),
            0);
  EXPECT_EQ(StatusOf(Head({{"Host", "[::1]:8080"},
                           {"Content-Type", "Application/JSON"},
                           {"Transfer-Encoding", "chunked"},
                           {"Content-Encoding", "gzip"}})),
            0);
}

TEST(HttpAdmission, HostsAreIpAddressesLocalhostOrAllowedNames) {
  const std::vector<std::string> allowed = {"sightline.lab"};
  for (const char* host :
       {"127.0.0.1", "127.0.0.1:80", "10.1.2.3:50", "[::1]:8080", "[fe80::1]", "localhost",
        "LOCALHOST:9", "robot.localhost", "sightline.lab:8080", "Sightline.Lab."})
    EXPECT_TRUE(IsAllowedHost(host, allowed)) << host;
  for (const char* host : {"evil.example", "evil.example:8080", "localhost.evil.example", "",
                           "[::1", "a:b:c", "sightline.lab.evil", "127.0.0.1.evil.example"})
    EXPECT_FALSE(IsAllowedHost(host, allowed)) << host;
  EXPECT_TRUE(IsAllowedHost("anything.example", {"*"}));
}

TEST(HttpAdmission, AForeignHostIsRefusedOnlyWhenHostsAreChecked) {
  const auto request = Head({{"Host", "evil.example:8080"},
                             {"Content-Type", "application/json"},
                             {"Content-Length", "2"}});
  EXPECT_EQ(StatusOf(request), 403);
  const AdmissionRules auth_on{1000, false, {}};
  EXPECT_EQ(StatusOf(request, true, auth_on), 0);
}

TEST(HttpAdmission, CrossSiteRequestsAreRefused) {
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1:8080"},
                           {"Origin", "http://evil.example"},
                           {"Content-Type", "application/json"},
                           {"Content-Length", "2"}})),
            403);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1:8080"},
                           {"Origin", "http://127.0.0.1:9999"},
                           {"Content-Type", "application/json"},
                           {"Content-Length", "2"}})),
            403)
      << "another port is another origin";
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1:8080"}, {"Origin", "null"}}), false), 403);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Sec-Fetch-Site", "cross-site"}}), false), 403);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Origin", "http://127.0.0.1:80"}}), false), 0)
      << "the default port is the same origin";
}

TEST(HttpAdmission, PostBodiesMustBeJsonOfAKnownEncodingAndSize) {
  const auto post = [](std::string type, std::string length) {
    return Head({{"Host", "127.0.0.1"}, {"Content-Type", type}, {"Content-Length", length}});
  };
  EXPECT_EQ(StatusOf(post("text/plain", "2")), 415);
  EXPECT_EQ(StatusOf(post("application/x-www-form-urlencoded", "2")), 415);
  EXPECT_EQ(StatusOf(post("application/jsonx", "2")), 415);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Content-Length", "2"}})), 415);
  EXPECT_EQ(StatusOf(post("application/json", "1001")), 413);
  EXPECT_EQ(StatusOf(post("application/json", "1000")), 0);
  EXPECT_EQ(StatusOf(post("application/json", "-1")), 400);
  EXPECT_EQ(StatusOf(post("application/json", "12abc")), 400);
  EXPECT_EQ(StatusOf(post("application/json", "99999999999999999999999")), 400);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Content-Type", "application/json"}})), 411);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"},
                           {"Content-Type", "application/json"},
                           {"Content-Length", "2"},
                           {"Content-Length", "3"}})),
            400);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"},
                           {"Content-Type", "application/json"},
                           {"Content-Length", "2"},
                           {"Transfer-Encoding", "chunked"}})),
            400)
      << "both framings: request smuggling";
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"},
                           {"Content-Type", "application/json"},
                           {"Transfer-Encoding", "gzip, chunked"}})),
            501);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"},
                           {"Content-Type", "application/json"},
                           {"Content-Length", "2"},
                           {"Content-Encoding", "zstd"}})),
            415);
}

TEST(HttpAdmission, OnlyApiPostsTakeABody) {
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}}), false), 0);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Content-Length", "0"}}), false), 0);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Content-Length", "5"}}), false), 400);
  EXPECT_EQ(StatusOf(Head({{"Host", "127.0.0.1"}, {"Transfer-Encoding", "chunked"}}), false), 400);
}

TEST(HttpAdmission, RefusalsNameWhatWasRefused) {
  const auto refusal = Admit(Head({{"Host", "127.0.0.1"},
                                   {"Content-Type", "application/json"},
                                   {"Content-Length", "5000"}}),
                             true, kRules);
  ASSERT_TRUE(refusal);
  EXPECT_EQ(refusal->status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refusal->status.error_message().find("--max-message-mb"), std::string::npos);
}

}  // namespace
}  // namespace sightline::server
