// ModelStore contract: access tokens, their listing and revocation.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "assertions.h"
#include "backends.h"
#include "storage/records.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using ::testing::HasSubstr;

class Tokens : public StoreTest {};

TEST_P(Tokens, PutSetsCreatedAtAndGetReturnsSaltAndHash) {
  v1::StoredToken given = Token(1, v1::ROLE_TRAINER);
  given.mutable_token()->set_revoked(true);  // ignored: a new token is valid
  given.mutable_token()->mutable_created_at()->set_seconds(5);
  const int64_t before = NowMicros();
  StatusOr<v1::Token> put = store_->PutToken(given);
  ASSERT_TRUE(IsOk(put));
  EXPECT_EQ(put->id(), "token-1");
  EXPECT_EQ(put->role(), v1::ROLE_TRAINER);
  EXPECT_EQ(put->namespace_(), "ns-1");
  EXPECT_EQ(put->description(), "robot 1");
  EXPECT_FALSE(put->revoked());
  EXPECT_GE(TimestampToMicros(put->created_at()), before);

  StatusOr<v1::StoredToken> got = store_->GetToken("token-1");
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(*put, got->token()));
  EXPECT_EQ(got->salt(), given.salt());
  EXPECT_EQ(got->key_sha256(), given.key_sha256());
}

TEST_P(Tokens, ADeclaredDetectorNoiseIsKeptFieldByFieldAndInItsColumns) {
  v1::StoredToken robot = Token(1);
  robot.mutable_token()->mutable_detector_noise()->set_position_m(0.005);
  robot.mutable_token()->mutable_detector_noise()->set_angle_deg(2.5);
  v1::StoredToken exact_angle = Token(2);
  exact_angle.mutable_token()->mutable_detector_noise()->set_angle_deg(0);  // 0 is declared
  ASSERT_TRUE(IsOk(store_->PutToken(robot)));
  ASSERT_TRUE(IsOk(store_->PutToken(exact_angle)));
  ASSERT_TRUE(IsOk(store_->PutToken(Token(3))));

  StatusOr<v1::StoredToken> got = store_->GetToken("token-1");
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(got->token().detector_noise(), robot.token().detector_noise()));
  got = store_->GetToken("token-2");
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(got->token().detector_noise().has_angle_deg());
  EXPECT_FALSE(got->token().detector_noise().has_position_m());
  got = store_->GetToken("token-3");
  ASSERT_TRUE(IsOk(got));
  EXPECT_FALSE(got->token().has_detector_noise());

  // Listing and revoking keep it.
  StatusOr<Page<v1::Token>> page = store_->ListTokens("", {});
  ASSERT_TRUE(IsOk(page));
  ASSERT_EQ(page->items.size(), 3u);
  EXPECT_TRUE(ProtoEqual(page->items[0].detector_noise(), robot.token().detector_noise()));
  StatusOr<v1::Token> revoked = store_->RevokeToken("token-1");
  ASSERT_TRUE(IsOk(revoked));
  EXPECT_TRUE(ProtoEqual(revoked->detector_noise(), robot.token().detector_noise()));

  const auto column = [&](const std::string& sql) { return GetParam().query_text(url_, sql); };
  EXPECT_EQ(column("SELECT position_noise_m FROM tokens WHERE id = 'token-1'"), "0.005");
  EXPECT_EQ(column("SELECT angle_noise_deg FROM tokens WHERE id = 'token-1'"), "2.5");
  EXPECT_EQ(column("SELECT COUNT(*) FROM tokens WHERE position_noise_m IS NULL"), "2");
  EXPECT_EQ(column("SELECT COUNT(*) FROM tokens WHERE angle_noise_deg IS NULL"), "1");
}

TEST_P(Tokens, ATakenIdIsAlreadyExistsAndTheFirstTokenStays) {
  ASSERT_TRUE(IsOk(store_->PutToken(Token(1))));
  v1::StoredToken other = Token(2, v1::ROLE_ADMIN);
  other.mutable_token()->set_id("token-1");
  EXPECT_TRUE(HasCode(store_->PutToken(other), Code::kAlreadyExists));
  StatusOr<v1::StoredToken> got = store_->GetToken("token-1");
  ASSERT_TRUE(IsOk(got));
  EXPECT_EQ(got->token().role(), v1::ROLE_ROBOT);
}

TEST_P(Tokens, MissingIdRoleSaltOrHashIsInvalidNamingIt) {
  struct Case {
    void (*damage)(v1::StoredToken&);
    const char* field;
  };
  const Case cases[] = {
      {[](v1::StoredToken& t) { t.mutable_token()->clear_id(); }, "token.id"},
      {[](v1::StoredToken& t) { t.mutable_token()->clear_role(); }, "token.role"},
      {[](v1::StoredToken& t) { t.clear_salt(); }, "salt"},
      {[](v1::StoredToken& t) { t.clear_key_sha256(); }, "key_sha256"},
  };
  for (const Case& c : cases) {
    v1::StoredToken token = Token(1);
    c.damage(token);
    StatusOr<v1::Token> put = store_->PutToken(token);
    EXPECT_TRUE(HasCode(put, Code::kInvalidArgument)) << c.field;
    EXPECT_THAT(put.status().message(), HasSubstr(c.field));
  }
  EXPECT_TRUE(HasCode(store_->GetToken("token-1"), Code::kNotFound));
}

TEST_P(Tokens, UnknownIdIsNotFoundInGetAndRevoke) {
  EXPECT_TRUE(HasCode(store_->GetToken("token-9"), Code::kNotFound));
  EXPECT_TRUE(HasCode(store_->RevokeToken("token-9"), Code::kNotFound));
}

TEST_P(Tokens, RevokeStampsOnceAndASecondRevokeChangesNothing) {
  ASSERT_TRUE(IsOk(store_->PutToken(Token(1))));
  const int64_t before = NowMicros();
  StatusOr<v1::Token> revoked = store_->RevokeToken("token-1");
  ASSERT_TRUE(IsOk(revoked));
  EXPECT_TRUE(revoked->revoked());
  EXPECT_GE(TimestampToMicros(revoked->revoked_at()), before);
  StatusOr<v1::Token> again = store_->RevokeToken("token-1");
  ASSERT_TRUE(IsOk(again));
  EXPECT_TRUE(ProtoEqual(*revoked, *again));
  StatusOr<v1::StoredToken> got = store_->GetToken("token-1");
  ASSERT_TRUE(IsOk(got));
  EXPECT_TRUE(ProtoEqual(*revoked, got->token()));
  // Another handle (a second replica) sees the revocation too.
  StatusOr<v1::StoredToken> elsewhere = OpenAgain()->GetToken("token-1");
  ASSERT_TRUE(IsOk(elsewhere));
  EXPECT_TRUE(elsewhere->token().revoked());
}

TEST_P(Tokens, ListIsOldestFirstInPagesWithoutSecretsAndKeepsRevokedOnes) {
  for (int seed = 1; seed <= 7; ++seed) ASSERT_TRUE(IsOk(store_->PutToken(Token(seed))));
  ASSERT_TRUE(IsOk(store_->RevokeToken("token-3")));
  std::vector<std::string> ids;
  std::string page_token;
  int pages = 0;
  do {
    StatusOr<Page<v1::Token>> page =
        store_->ListTokens("", {.page_size = 3, .page_token = page_token});
    ASSERT_TRUE(IsOk(page));
    for (const v1::Token& token : page->items) {
      ids.push_back(token.id());
      EXPECT_EQ(token.revoked(), token.id() == "token-3");
    }
    page_token = page->next_page_token;
    ++pages;
  } while (!page_token.empty());
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(ids, (std::vector<std::string>{"token-1", "token-2", "token-3", "token-4", "token-5",
                                           "token-6", "token-7"}));
  EXPECT_TRUE(HasCode(store_->ListTokens("", {.page_size = 3, .page_token = "zz"}),
                      Code::kInvalidArgument));
}

TEST_P(Tokens, ListOfOneNamespaceLeavesOutEveryOtherInEveryPage) {
  for (int seed = 1; seed <= 9; ++seed) {
    v1::StoredToken token = Token(seed);
    token.mutable_token()->set_namespace_(seed % 3 == 0 ? "lab" : "other");
    ASSERT_TRUE(IsOk(store_->PutToken(token)));
  }
  std::vector<std::string> ids;
  std::string page_token;
  do {
    StatusOr<Page<v1::Token>> page =
        store_->ListTokens("lab", {.page_size = 2, .page_token = page_token});
    ASSERT_TRUE(IsOk(page));
    for (const v1::Token& token : page->items) {
      EXPECT_EQ(token.namespace_(), "lab") << token.id();
      ids.push_back(token.id());
    }
    page_token = page->next_page_token;
  } while (!page_token.empty());
  EXPECT_EQ(ids, (std::vector<std::string>{"token-3", "token-6", "token-9"}));
  StatusOr<Page<v1::Token>> none = store_->ListTokens("nobody", {});
  ASSERT_TRUE(IsOk(none));
  EXPECT_TRUE(none->items.empty());
}

INSTANTIATE_TEST_SUITE_P(Backends, Tokens, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
