#include "server/rate_limiter.h"

#include <gtest/gtest.h>

#include <string>

namespace sightline::server {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

const Clock::time_point kStart{std::chrono::hours(1)};

int AdmittedAt(RateLimiter& limiter, const std::string& key, Clock::time_point when, int tries) {
  int admitted = 0;
  for (int i = 0; i < tries; ++i) admitted += limiter.Admit(key, when) ? 1 : 0;
  return admitted;
}

TEST(RateLimiter, WithoutARateEveryRequestIsAdmitted) {
  RateLimiter limiter({0.0, 0.0});
  EXPECT_FALSE(limiter.enabled());
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart, 10000), 10000);
}

TEST(RateLimiter, ABurstIsAdmittedThenOneRequestPerRefill) {
  RateLimiter limiter({2.0, 3.0});  // 2 per second, 3 at once
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart, 10), 3);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(499), 10), 0);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(500), 10), 1);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(1500), 10), 2);
}

TEST(RateLimiter, AnIdleBucketRefillsToTheBurstAndNoFurther) {
  RateLimiter limiter({10.0, 5.0});
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart, 5), 5);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + std::chrono::hours(1), 100), 5);
}

TEST(RateLimiter, EachKeyHasItsOwnBucket) {
  RateLimiter limiter({1.0, 2.0});
  EXPECT_EQ(AdmittedAt(limiter, "robot", kStart, 5), 2);
  EXPECT_EQ(AdmittedAt(limiter, "trainer", kStart, 5), 2);
  EXPECT_EQ(AdmittedAt(limiter, "robot", kStart, 5), 0);
}

TEST(RateLimiter, ABurstBelowOneStillAdmitsOneRequest) {
  RateLimiter limiter({1.0, 0.25});
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart, 5), 1);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(1000), 5), 1);
}

TEST(RateLimiter, ACallerSeenOutOfOrderGainsNothing) {
  RateLimiter limiter({1.0, 1.0});
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(1000), 1), 1);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart, 1), 0);  // a thread whose clock read came first
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(1999), 1), 0);
  EXPECT_EQ(AdmittedAt(limiter, "tok", kStart + milliseconds(2000), 1), 1);
}

TEST(RateLimiter, DroppingRefilledBucketsKeepsAnEmptiedOne) {
  RateLimiter limiter({1.0, 1.0});
  for (int i = 0; i < 20000; ++i) ASSERT_TRUE(limiter.Admit("caller-" + std::to_string(i), kStart));
  ASSERT_EQ(AdmittedAt(limiter, "hot", kStart + milliseconds(999), 1), 1);
  // A second later the callers' buckets are full again and a new caller
  // makes the limiter drop them; "hot" refilled only a thousandth.
  const Clock::time_point later = kStart + milliseconds(1000);
  EXPECT_TRUE(limiter.Admit("newcomer", later));
  EXPECT_EQ(AdmittedAt(limiter, "hot", later, 1), 0);
  EXPECT_EQ(AdmittedAt(limiter, "caller-0", later, 2), 1);  // a fresh bucket: the burst, once
}

TEST(RateLimiter, ExhaustedTellsWhatAdmitWouldSayAndCountsNothing) {
  RateLimiter limiter({1.0, 2.0});
  EXPECT_FALSE(limiter.Exhausted("address", kStart));  // never seen: a full bucket
  ASSERT_TRUE(limiter.Admit("address", kStart));
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(limiter.Exhausted("address", kStart));
  ASSERT_TRUE(limiter.Admit("address", kStart));
  EXPECT_TRUE(limiter.Exhausted("address", kStart));
  EXPECT_TRUE(limiter.Exhausted("address", kStart + milliseconds(999)));
  EXPECT_FALSE(limiter.Exhausted("address", kStart + milliseconds(1000)));
  EXPECT_FALSE(RateLimiter({0.0, 0.0}).Exhausted("address", kStart));  // no limit
}

}  // namespace
}  // namespace sightline::server
