// ModelStore contract: a whole store exported and imported into a new one
// (of the same backend, and of every other) holds the same records, ids,
// versions, counters, revisions and timestamps; imports are all or nothing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "assertions.h"
#include "backends.h"
#include "storage/store_check.h"
#include "test_records.h"

namespace sightline::storage::testing {
namespace {

using std::chrono::seconds;
using ::testing::HasSubstr;

class Export : public StoreTest {
 protected:
  // A store with some of everything, including what a naive copy loses:
  // deleted versions (counters), a job held under a lease, a session with
  // revision > 1.
  void Populate() {
    ASSERT_TRUE(
        IsOk(store_->PutDemonstration(kDefaultNamespace, Demo("breakfast", 3, 1, "upload-1"))));
    ASSERT_TRUE(IsOk(store_->PutDemonstration(kDefaultNamespace, Demo("coffee", 2, 2))));
    for (int seed = 1; seed <= 3; ++seed)
      ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("breakfast", seed))));
    ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, Model("coffee", 4))));
    ASSERT_TRUE(
        IsOk(store_->DeleteModel(kDefaultNamespace, "breakfast", 3)));  // the next number stays 4
    ASSERT_TRUE(IsOk(store_->CreateJob(kDefaultNamespace, LearnJob("breakfast"))));
    ASSERT_TRUE(IsOk(store_->CreateJob(kDefaultNamespace, LearnJob("coffee"))));
    ASSERT_TRUE(IsOk(store_->ClaimJob("worker-a", seconds(60))));
    ASSERT_TRUE(IsOk(store_->PutEnvironment(kDefaultNamespace, Environment("lab", 1))));
    ASSERT_TRUE(IsOk(store_->PutEnvironment(kDefaultNamespace, Environment("lab", 2))));
    ASSERT_TRUE(IsOk(store_->DeleteEnvironment(kDefaultNamespace, "lab", 2)));
    StatusOr<v1::SearchSession> search = store_->CreateSearch(kDefaultNamespace, Search(1));
    ASSERT_TRUE(IsOk(search));
    search->set_state(v1::SEARCH_COMPLETE);
    ASSERT_TRUE(IsOk(store_->UpdateSearch(kDefaultNamespace, *search)));
    search_id_ = search->id();
    ASSERT_TRUE(IsOk(store_->PutToken(Token(1, v1::ROLE_ADMIN))));
    v1::StoredToken robot = Token(2);
    robot.mutable_token()->mutable_detector_noise()->set_position_m(0.005);
    ASSERT_TRUE(IsOk(store_->PutToken(robot)));
    ASSERT_TRUE(IsOk(store_->RevokeToken("token-2")));
  }

  static std::vector<v1::StoreRecord> ExportAll(ModelStore& store) {
    std::vector<v1::StoreRecord> records;
    const Status status = store.ExportRecords([&](const v1::StoreRecord& record) {
      records.push_back(record);
      return Status::Ok();
    });
    EXPECT_TRUE(IsOk(status));
    return records;
  }

  static Status ImportAll(ModelStore& store, const std::vector<v1::StoreRecord>& records) {
    size_t next = 0;
    return store.ImportRecords([&]() -> StatusOr<std::optional<v1::StoreRecord>> {
      if (next == records.size()) return std::optional<v1::StoreRecord>();
      return std::optional<v1::StoreRecord>(records[next++]);
    });
  }

  // A new, empty store of `backend`, kept alive by the test.
  ModelStore& NewStore(const Backend& backend) {
    // A directory per store: file-based backends name their file after it.
    const std::filesystem::path dir = other_dir_.path() / std::to_string(others_.size());
    std::filesystem::create_directories(dir);
    StatusOr<std::unique_ptr<ModelStore>> store = OpenModelStore(backend.fresh_url(dir));
    EXPECT_TRUE(IsOk(store));
    others_.push_back(std::move(*store));
    return *others_.back();
  }

  // Everything a client can read, for comparing two stores.
  static void ExpectSameContent(ModelStore& expected, ModelStore& actual,
                                const std::string& search_id) {
    auto demos = expected.ListDemonstrations(kDefaultNamespace, "", {.page_size = 1000});
    auto demos_actual = actual.ListDemonstrations(kDefaultNamespace, "", {.page_size = 1000});
    ASSERT_TRUE(IsOk(demos) && IsOk(demos_actual));
    ASSERT_EQ(demos->items.size(), demos_actual->items.size());
    for (size_t i = 0; i < demos->items.size(); ++i) {
      EXPECT_TRUE(ProtoEqual(demos->items[i], demos_actual->items[i]));
      auto full = expected.GetDemonstration(kDefaultNamespace, demos->items[i].id(), true);
      auto full_actual = actual.GetDemonstration(kDefaultNamespace, demos->items[i].id(), true);
      ASSERT_TRUE(IsOk(full) && IsOk(full_actual));
      EXPECT_TRUE(ProtoEqual(*full, *full_actual));
    }
    for (const std::string name : {"breakfast", "coffee"}) {
      auto versions = expected.ListModels(kDefaultNamespace, name, {.page_size = 1000});
      auto versions_actual = actual.ListModels(kDefaultNamespace, name, {.page_size = 1000});
      ASSERT_TRUE(IsOk(versions) && IsOk(versions_actual));
      ASSERT_EQ(versions->items.size(), versions_actual->items.size()) << name;
      for (size_t i = 0; i < versions->items.size(); ++i) {
        auto full = expected.GetModel(kDefaultNamespace, name, versions->items[i].version(), true);
        auto full_actual =
            actual.GetModel(kDefaultNamespace, name, versions->items[i].version(), true);
        ASSERT_TRUE(IsOk(full) && IsOk(full_actual));
        EXPECT_TRUE(ProtoEqual(*full, *full_actual));
      }
    }
    auto latest = expected.LatestModelVersions(kDefaultNamespace);
    auto latest_actual = actual.LatestModelVersions(kDefaultNamespace);
    ASSERT_TRUE(IsOk(latest) && IsOk(latest_actual));
    EXPECT_EQ(*latest, *latest_actual);
    auto jobs = expected.ListJobs(kDefaultNamespace, "", {.page_size = 1000});
    auto jobs_actual = actual.ListJobs(kDefaultNamespace, "", {.page_size = 1000});
    ASSERT_TRUE(IsOk(jobs) && IsOk(jobs_actual));
    ASSERT_EQ(jobs->items.size(), jobs_actual->items.size());
    for (size_t i = 0; i < jobs->items.size(); ++i) {
      EXPECT_TRUE(ProtoEqual(jobs->items[i], jobs_actual->items[i]));
    }
    auto environment = expected.GetEnvironment(kDefaultNamespace, "lab", 0, true);
    auto environment_actual = actual.GetEnvironment(kDefaultNamespace, "lab", 0, true);
    ASSERT_TRUE(IsOk(environment) && IsOk(environment_actual));
    EXPECT_TRUE(ProtoEqual(*environment, *environment_actual));
    auto search = expected.GetSearch(kDefaultNamespace, search_id);
    auto search_actual = actual.GetSearch(kDefaultNamespace, search_id);
    ASSERT_TRUE(IsOk(search) && IsOk(search_actual));
    EXPECT_TRUE(ProtoEqual(*search, *search_actual));
    for (const std::string id : {"token-1", "token-2"}) {
      auto token = expected.GetToken(id);
      auto token_actual = actual.GetToken(id);
      ASSERT_TRUE(IsOk(token) && IsOk(token_actual));
      EXPECT_TRUE(ProtoEqual(*token, *token_actual));
    }
  }

  std::string search_id_;
  TempDir other_dir_;
  std::vector<std::unique_ptr<ModelStore>> others_;
};

TEST_P(Export, RecordsComeInTheDocumentedOrderWithEverythingKept) {
  Populate();
  const std::vector<v1::StoreRecord> records = ExportAll(*store_);
  std::vector<v1::StoreRecord::RecordCase> kinds;
  for (const auto& record : records) kinds.push_back(record.record_case());
  using R = v1::StoreRecord;
  EXPECT_EQ(kinds, (std::vector<R::RecordCase>{
                       R::kDemonstration, R::kDemonstration, R::kModel, R::kModel, R::kModel,
                       R::kModelCounter, R::kModelCounter, R::kJob, R::kJob, R::kEnvironment,
                       R::kEnvironmentCounter, R::kSearch, R::kToken, R::kToken}));
  ASSERT_EQ(records.size(), kinds.size());
  // Demonstrations by upload, with their snapshots.
  EXPECT_EQ(records[0].demonstration().category(), "breakfast");
  EXPECT_EQ(records[0].demonstration().idempotency_key(), "upload-1");
  EXPECT_EQ(records[0].demonstration().snapshots_size(), 3);
  // Models by name and version, in full; the deleted version is gone but
  // its number is still counted.
  EXPECT_EQ(records[2].model().name(), "breakfast");
  EXPECT_EQ(records[2].model().version(), 1);
  EXPECT_EQ(records[3].model().version(), 2);
  EXPECT_EQ(records[4].model().name(), "coffee");
  EXPECT_GT(records[2].model().isms(0).members(0).relations_size(), 0);
  EXPECT_EQ(records[5].model_counter().name(), "breakfast");
  EXPECT_EQ(records[5].model_counter().last_version(), 3);
  // Jobs by creation, the claimed one with its holder and lease.
  EXPECT_EQ(records[7].job().job().category(), "breakfast");
  EXPECT_EQ(records[7].job().job().state(), v1::JOB_STATE_RUNNING);
  EXPECT_EQ(records[7].job().worker(), "worker-a");
  EXPECT_GT(records[7].job().lease_until_micros(), 0);
  EXPECT_EQ(records[8].job().job().state(), v1::JOB_STATE_QUEUED);
  EXPECT_TRUE(records[8].job().worker().empty());
  EXPECT_GT(records[9].environment().map().cells().size(), 0u);
  EXPECT_EQ(records[10].environment_counter().last_version(), 2);
  EXPECT_EQ(records[11].search().revision(), 2);
  // Tokens by creation, with their salted hashes and revocation.
  EXPECT_EQ(records[12].token().token().role(), v1::ROLE_ADMIN);
  EXPECT_EQ(records[12].token().key_sha256().size(), 32u);
  EXPECT_FALSE(records[12].token().token().revoked());
  EXPECT_TRUE(records[13].token().token().revoked());
  EXPECT_TRUE(records[13].token().token().has_revoked_at());
}

TEST_P(Export, ImportedIntoANewStoreOfEveryBackendEverythingReadsTheSame) {
  Populate();
  const std::vector<v1::StoreRecord> records = ExportAll(*store_);
  for (const Backend& backend : AllBackends()) {
    SCOPED_TRACE("into " + backend.name);
    ModelStore& target = NewStore(backend);
    ASSERT_TRUE(IsOk(ImportAll(target, records)));
    ExpectSameContent(*store_, target, search_id_);
    // Exporting the copy gives the same records again.
    const std::vector<v1::StoreRecord> again = ExportAll(target);
    ASSERT_EQ(again.size(), records.size());
    for (size_t i = 0; i < records.size(); ++i) EXPECT_TRUE(ProtoEqual(records[i], again[i])) << i;
    // Counters came along: numbers used before are not handed out again.
    auto next_model = target.PutModel(kDefaultNamespace, Model("breakfast", 9));
    ASSERT_TRUE(IsOk(next_model));
    EXPECT_EQ(next_model->version(), 4);
    auto next_environment = target.PutEnvironment(kDefaultNamespace, Environment("lab", 9));
    ASSERT_TRUE(IsOk(next_environment));
    EXPECT_EQ(next_environment->version(), 3);
    // The lease came along: the running job is not claimable yet, the queued one is.
    auto claimed = target.ClaimJob("worker-b", seconds(60));
    ASSERT_TRUE(IsOk(claimed));
    ASSERT_TRUE(claimed->has_value());
    EXPECT_EQ((*claimed)->category(), "coffee");
    // The idempotency key came along: a retry of the upload is recognized.
    auto retried = target.PutDemonstration(kDefaultNamespace, Demo("breakfast", 3, 1, "upload-1"));
    ASSERT_TRUE(IsOk(retried));
    EXPECT_EQ(retried->id(), records[0].demonstration().id());
  }
}

TEST_P(Export, ImportIntoAStoreThatHoldsAnythingIsRefusedAndChangesNothing) {
  Populate();
  const std::vector<v1::StoreRecord> records = ExportAll(*store_);
  for (const Backend& backend : AllBackends()) {
    SCOPED_TRACE("into " + backend.name);
    ModelStore& target = NewStore(backend);
    ASSERT_TRUE(IsOk(target.PutEnvironment(kDefaultNamespace, Environment("other", 3))));
    const Status status = ImportAll(target, records);
    EXPECT_TRUE(HasCode(status, Code::kFailedPrecondition));
    EXPECT_THAT(status.message(), HasSubstr("not empty"));
    auto demos = target.ListDemonstrations(kDefaultNamespace, "", {});
    ASSERT_TRUE(IsOk(demos));
    EXPECT_TRUE(demos->items.empty());
  }
}

TEST_P(Export, ADamagedOrCutOffImportLeavesTheNewStoreEmpty) {
  Populate();
  const std::vector<v1::StoreRecord> records = ExportAll(*store_);
  ASSERT_GE(records.size(), 4u);
  struct Case {
    std::string what;
    std::function<Status(ModelStore&)> import;
    Code code;
    std::string message;
  };
  std::vector<v1::StoreRecord> damaged = records;
  damaged[3].mutable_model()->mutable_isms(0)->mutable_members(0)->set_relations(0, 42.0);
  std::vector<v1::StoreRecord> duplicated = records;
  duplicated.insert(duplicated.begin() + 1, records[0]);
  std::vector<v1::StoreRecord> header_inside = records;
  header_inside.insert(header_inside.begin() + 2, v1::StoreRecord());
  header_inside[2].mutable_header()->set_format(1);
  const std::vector<Case> cases = {
      {"a model whose content no longer matches its checksum",
       [&](ModelStore& s) { return ImportAll(s, damaged); }, Code::kDataLoss, "record 4 (model"},
      {"the same demonstration twice", [&](ModelStore& s) { return ImportAll(s, duplicated); },
       Code::kAlreadyExists, ""},
      {"a header among the data", [&](ModelStore& s) { return ImportAll(s, header_inside); },
       Code::kInvalidArgument, "record 3"},
      {"the reader fails half way (a cut-off file)",
       [&](ModelStore& s) {
         size_t next = 0;
         return s.ImportRecords([&]() -> StatusOr<std::optional<v1::StoreRecord>> {
           if (next == records.size() / 2) return Status(Code::kDataLoss, "file ends early");
           return std::optional<v1::StoreRecord>(records[next++]);
         });
       },
       Code::kDataLoss, "file ends early"},
  };
  for (const Case& c : cases) {
    for (const Backend& backend : AllBackends()) {
      SCOPED_TRACE(c.what + ", into " + backend.name);
      ModelStore& target = NewStore(backend);
      const Status status = c.import(target);
      EXPECT_TRUE(HasCode(status, c.code));
      EXPECT_THAT(status.message(), HasSubstr(c.message));
      // Nothing of it stayed: the same import goes through afterwards.
      auto latest = target.LatestModelVersions(kDefaultNamespace);
      ASSERT_TRUE(IsOk(latest));
      EXPECT_TRUE(latest->empty());
      EXPECT_TRUE(IsOk(ImportAll(target, records)));
    }
  }
}

TEST_P(Export, AnEmptyStoreExportsNothingAndAFailingSinkStopsTheExport) {
  EXPECT_TRUE(ExportAll(*store_).empty());
  Populate();
  int seen = 0;
  const Status status = store_->ExportRecords([&](const v1::StoreRecord&) {
    ++seen;
    return seen == 3 ? Status(Code::kUnavailable, "disk full") : Status::Ok();
  });
  EXPECT_TRUE(HasCode(status, Code::kUnavailable));
  EXPECT_EQ(status.message(), "disk full");
  EXPECT_EQ(seen, 3);
}

TEST_P(Export, ARecordDamagedInTheStoreIsDataLossOnExport) {
  Populate();
  GetParam().corrupt_model(url_, "breakfast", 2);
  const Status status = store_->ExportRecords([](const v1::StoreRecord&) { return Status::Ok(); });
  EXPECT_TRUE(HasCode(status, Code::kDataLoss));
  EXPECT_THAT(status.message(), HasSubstr("breakfast"));
}

TEST_P(Export, CheckStorePassesAWholeStoreAndSeesEveryRecord) {
  Populate();
  int seen = 0;
  const Status status = CheckStore(*store_, [&](const v1::StoreRecord&) { ++seen; });
  EXPECT_TRUE(IsOk(status));
  EXPECT_EQ(seen, static_cast<int>(ExportAll(*store_).size()));
  EXPECT_TRUE(IsOk(CheckStore(NewStore(GetParam()), [](const v1::StoreRecord&) {})));
}

TEST_P(Export, CheckStoreFindsDamagedSnapshotsAndMapsAsDataLossNamingTheRecord) {
  Populate();
  StatusOr<Page<v1::Demonstration>> demos =
      store_->ListDemonstrations(kDefaultNamespace, "coffee", {});
  ASSERT_TRUE(IsOk(demos));
  ASSERT_EQ(demos->items.size(), 1u);
  GetParam().corrupt_snapshots(url_, demos->items[0].id());
  Status status = CheckStore(*store_, [](const v1::StoreRecord&) {});
  EXPECT_TRUE(HasCode(status, Code::kDataLoss));
  EXPECT_THAT(status.message(), HasSubstr(demos->items[0].id()));

  ASSERT_TRUE(IsOk(store_->DeleteDemonstration(kDefaultNamespace, demos->items[0].id())));
  ASSERT_TRUE(IsOk(CheckStore(*store_, [](const v1::StoreRecord&) {})));
  GetParam().corrupt_environment(url_, "lab", 1);
  status = CheckStore(*store_, [](const v1::StoreRecord&) {});
  EXPECT_TRUE(HasCode(status, Code::kDataLoss));
  EXPECT_THAT(status.message(), HasSubstr("lab"));
}

// Issue 18, item 7: a model whose relations were NaN passed `admin check`,
// though ImportModel refused it. The check applies the same rule.
TEST_P(Export, CheckStoreAppliesTheModelRulesOfImportModel) {
  v1::SceneModel model = Model("nan_model", 3);
  model.mutable_isms(1)->mutable_members(0)->set_relations(4, std::nan(""));
  ASSERT_TRUE(IsOk(store_->PutModel(kDefaultNamespace, model)));
  const Status status = CheckStore(*store_, [](const v1::StoreRecord&) {});
  EXPECT_TRUE(HasCode(status, Code::kDataLoss));
  EXPECT_THAT(status.message(), HasSubstr("nan_model"));
  EXPECT_THAT(status.message(), HasSubstr("model.isms[1].members[0].relations: must be finite"));
}

INSTANTIATE_TEST_SUITE_P(Backends, Export, ::testing::ValuesIn(AllBackends()), BackendName);

}  // namespace
}  // namespace sightline::storage::testing
