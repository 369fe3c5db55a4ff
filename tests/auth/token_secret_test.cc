#include "auth/token_secret.h"

#include <gtest/gtest.h>

#include <set>

namespace sightline::auth {
namespace {

TEST(TokenSecret, IssuedSecretsParseBackAndTheirKeyMatches) {
  const std::optional<IssuedSecret> issued = IssueSecret();
  ASSERT_TRUE(issued.has_value());
  EXPECT_EQ(issued->secret.size(), 3u + 16 + 1 + 64);
  EXPECT_TRUE(issued->secret.starts_with("sl_" + issued->id + "_"));
  EXPECT_EQ(issued->salt.size(), 16u);
  EXPECT_EQ(issued->key_sha256.size(), 32u);
  const std::optional<PresentedSecret> presented = ParseSecret(issued->secret);
  ASSERT_TRUE(presented.has_value());
  EXPECT_EQ(presented->id, issued->id);
  EXPECT_TRUE(KeyMatches(presented->key, issued->salt, issued->key_sha256));
  // The hash is not the key: the secret appears nowhere in what is stored.
  EXPECT_EQ(issued->key_sha256.find(presented->key), std::string::npos);
}

TEST(TokenSecret, EverySecretIdAndSaltIsNew) {
  std::set<std::string> ids, secrets, salts;
  for (int i = 0; i < 100; ++i) {
    const std::optional<IssuedSecret> issued = IssueSecret();
    ASSERT_TRUE(issued.has_value());
    ids.insert(issued->id);
    secrets.insert(issued->secret);
    salts.insert(issued->salt);
  }
  EXPECT_EQ(ids.size(), 100u);
  EXPECT_EQ(secrets.size(), 100u);
  EXPECT_EQ(salts.size(), 100u);
}

TEST(TokenSecret, AnotherKeySaltOrHashDoesNotMatch) {
  const IssuedSecret a = *IssueSecret();
  const IssuedSecret b = *IssueSecret();
  const std::string key_a = ParseSecret(a.secret)->key;
  const std::string key_b = ParseSecret(b.secret)->key;
  EXPECT_FALSE(KeyMatches(key_b, a.salt, a.key_sha256));
  EXPECT_FALSE(KeyMatches(key_a, b.salt, a.key_sha256));
  EXPECT_FALSE(KeyMatches(key_a, a.salt, b.key_sha256));
  EXPECT_FALSE(KeyMatches(key_a, a.salt, ""));
  EXPECT_FALSE(KeyMatches(key_a, a.salt, a.key_sha256.substr(0, 31)));
  std::string flipped = key_a;
  flipped[10] = flipped[10] == '0' ? '1' : '0';
  EXPECT_FALSE(KeyMatches(flipped, a.salt, a.key_sha256));
}

TEST(TokenSecret, AnythingButTheIssuedFormIsRefused) {
  const std::string good = IssueSecret()->secret;
  std::string upper = good;
  upper[5] = 'A';
  const std::string bad[] = {
      "",
      "sl_",
      good.substr(0, good.size() - 1),             // one digit short
      good + "0",                                  // one too many
      "xx" + good.substr(2),                       // another prefix
      good.substr(0, 19) + "-" + good.substr(20),  // no separator
      upper,                                       // not lower-case hex
      "Bearer " + good,
  };
  for (const std::string& secret : bad) EXPECT_FALSE(ParseSecret(secret).has_value()) << secret;
}

TEST(TokenSecret, StoredTokenKeepsTheHashAndNeverTheSecret) {
  const IssuedSecret issued = *IssueSecret();
  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_TRAINER);
  request.set_namespace_("lab");
  request.set_description("arm 2");
  const v1::StoredToken stored = StoredTokenOf(issued, request);
  EXPECT_EQ(stored.token().id(), issued.id);
  EXPECT_EQ(stored.token().role(), v1::ROLE_TRAINER);
  EXPECT_EQ(stored.token().namespace_(), "lab");
  EXPECT_EQ(stored.token().description(), "arm 2");
  EXPECT_FALSE(stored.token().has_detector_noise());
  EXPECT_EQ(stored.salt(), issued.salt);
  EXPECT_EQ(stored.key_sha256(), issued.key_sha256);
  EXPECT_EQ(stored.SerializeAsString().find(ParseSecret(issued.secret)->key), std::string::npos);
}

TEST(TokenSecret, StoredTokenKeepsTheDeclaredDetectorNoise) {
  v1::CreateTokenRequest request;
  request.set_role(v1::ROLE_ROBOT);
  request.set_namespace_("lab");
  request.mutable_detector_noise()->set_angle_deg(0);  // exact in angle; position undeclared
  const v1::StoredToken stored = StoredTokenOf(*IssueSecret(), request);
  EXPECT_TRUE(stored.token().detector_noise().has_angle_deg());
  EXPECT_EQ(stored.token().detector_noise().angle_deg(), 0);
  EXPECT_FALSE(stored.token().detector_noise().has_position_m());
}

}  // namespace
}  // namespace sightline::auth
