// Paging rules shared by the backends.

#include "storage/page_token.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "assertions.h"

namespace sightline::storage::testing {
namespace {

using ::testing::StartsWith;

TEST(PageToken, PageSizeDefaultsAndCaps) {
  EXPECT_EQ(EffectivePageSize({.page_size = 0}), 50);
  EXPECT_EQ(EffectivePageSize({.page_size = -3}), 50);
  EXPECT_EQ(EffectivePageSize({.page_size = 7}), 7);
  EXPECT_EQ(EffectivePageSize({.page_size = 1000}), 1000);
  EXPECT_EQ(EffectivePageSize({.page_size = 1001}), 1000);
}

TEST(PageToken, KeysRoundTrip) {
  for (const std::string& key :
       std::vector<std::string>{"", "breakfast", "with:colon", std::string("\0\xff", 2)}) {
    StatusOr<std::optional<std::string>> decoded =
        DecodePageToken("models", EncodePageToken("models", key));
    ASSERT_TRUE(IsOk(decoded));
    EXPECT_EQ(decoded->value_or("<none>"), key);
  }
  StatusOr<std::optional<int64_t>> number =
      DecodeIntPageToken("jobs", EncodePageToken("jobs", int64_t{-42}));
  ASSERT_TRUE(IsOk(number));
  EXPECT_EQ(number->value_or(0), -42);
}

TEST(PageToken, EmptyTokenIsTheFirstPage) {
  StatusOr<std::optional<std::string>> decoded = DecodePageToken("models", "");
  ASSERT_TRUE(IsOk(decoded));
  EXPECT_FALSE(decoded->has_value());
}

TEST(PageToken, ForeignAndMalformedTokensAreRefused) {
  const std::string jobs_token = EncodePageToken("jobs", int64_t{3});
  for (const std::string& token : std::vector<std::string>{jobs_token, "abc", "zz", "ABCD",
                                                           EncodePageToken("demonstrations", "x12"),
                                                           EncodePageToken("demonstrations", "")}) {
    StatusOr<std::optional<int64_t>> decoded = DecodeIntPageToken("demonstrations", token);
    EXPECT_TRUE(HasCode(decoded, Code::kInvalidArgument)) << token;
    EXPECT_THAT(decoded.status().message(), StartsWith("page_token: ")) << token;
  }
}

}  // namespace
}  // namespace sightline::storage::testing
