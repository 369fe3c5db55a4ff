// PostgresServer and SharedPostgres: what the storage and integration tests
// rely on them for.

#include "tests/support/postgres_server.h"

#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

namespace sightline::testing {
namespace {

namespace fs = std::filesystem;

// The first column of the first row of `sql` on `url`, or "error: ...".
std::string Query(const std::string& url, const std::string& sql) {
  PGconn* conn = PQconnectdb(url.c_str());
  std::string text;
  if (PQstatus(conn) != CONNECTION_OK) {
    text = std::string("error: ") + PQerrorMessage(conn);
  } else {
    PGresult* result = PQexec(conn, sql.c_str());
    const ExecStatusType status = PQresultStatus(result);
    if (status == PGRES_TUPLES_OK && PQntuples(result) > 0) {
      text = PQgetvalue(result, 0, 0);
    } else if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) {
      text = std::string("error: ") + PQresultErrorMessage(result);
    }
    PQclear(result);
  }
  PQfinish(conn);
  return text;
}

bool Answers(const std::string& url_base) {
  return PQping((url_base + "/postgres?connect_timeout=2").c_str()) == PQPING_OK;
}

std::string DatabaseName(const std::string& url) { return url.substr(url.rfind('/') + 1); }

class PostgresServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SIGHTLINE_REQUIRE_POSTGRES();
    server_ = PostgresServer::Start();
    ASSERT_NE(server_, nullptr);
  }

  std::unique_ptr<PostgresServer> server_;
};

TEST_F(PostgresServerTest, CreatesSeparateDatabasesReachableByUrl) {
  EXPECT_GT(server_->port(), 0);
  EXPECT_TRUE(server_->running());
  EXPECT_EQ(server_->Url("x"),
            "postgresql://postgres@127.0.0.1:" + std::to_string(server_->port()) + "/x");
  const std::string first = server_->CreateDatabase();
  const std::string second = server_->CreateDatabase();
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(second.empty());
  EXPECT_NE(first, second);
  EXPECT_TRUE(first.starts_with(server_->UrlBase() + "/"));

  EXPECT_EQ(Query(first, "SELECT current_database()"), DatabaseName(first));
  EXPECT_EQ(Query(second, "SELECT current_database()"), DatabaseName(second));
  EXPECT_EQ(Query(first, "CREATE TABLE models (name text, bytes bytea)"), "");
  EXPECT_EQ(Query(first, "SELECT count(*) FROM pg_tables WHERE tablename = 'models'"), "1");
  EXPECT_EQ(Query(second, "SELECT count(*) FROM pg_tables WHERE tablename = 'models'"), "0");
  EXPECT_EQ(Query(first, "SHOW fsync"), "off");
  EXPECT_EQ(Query(first, "SHOW max_connections"), "200");
  EXPECT_EQ(Query(first, "SHOW server_encoding"), "UTF8");
}

TEST_F(PostgresServerTest, StopThenStartAgainKeepsPortAndData) {
  const std::string url = server_->CreateDatabase();
  ASSERT_FALSE(url.empty());
  ASSERT_EQ(Query(url, "CREATE TABLE t AS SELECT 42 AS answer"), "");
  const int port = server_->port();

  ASSERT_TRUE(server_->Stop());
  EXPECT_FALSE(server_->running());
  EXPECT_FALSE(Answers(server_->UrlBase()));
  EXPECT_TRUE(Query(url, "SELECT 1").starts_with("error: ")) << Query(url, "SELECT 1");

  ASSERT_TRUE(server_->StartAgain());
  EXPECT_TRUE(server_->running());
  EXPECT_EQ(server_->port(), port);
  EXPECT_EQ(Query(url, "SELECT answer FROM t"), "42");
}

TEST_F(PostgresServerTest, KillThenStartAgainRecoversCommittedData) {
  const std::string url = server_->CreateDatabase();
  ASSERT_FALSE(url.empty());
  ASSERT_EQ(Query(url, "CREATE TABLE t AS SELECT 7 AS answer"), "");

  ASSERT_TRUE(server_->Kill());
  EXPECT_FALSE(Answers(server_->UrlBase()));
  ASSERT_TRUE(server_->StartAgain());
  EXPECT_EQ(Query(url, "SELECT answer FROM t"), "7");
}

TEST_F(PostgresServerTest, DestructorStopsTheServerAndRemovesItsDirectory) {
  const fs::path dir = server_->dir();
  const std::string url_base = server_->UrlBase();
  ASSERT_TRUE(fs::exists(dir / "data" / "PG_VERSION"));
  server_.reset();
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(Answers(url_base));
}

using PostgresServerDeathTest = PostgresServerTest;

// A test process that crashes (or is killed by a ctest timeout) runs no
// destructors: the watchdog stops its server and removes the directory.
TEST_F(PostgresServerDeathTest, ServerGoesAwayWithTheProcessThatStartedIt) {
  server_.reset();  // this test starts its server in the child
  const fs::path note = fs::temp_directory_path() / ("pg-death-" + std::to_string(getpid()));
  EXPECT_DEATH(
      {
        std::unique_ptr<PostgresServer> server = PostgresServer::Start();
        std::ofstream(note) << server->dir().string() << "\n" << server->UrlBase() << "\n";
        std::_Exit(1);  // as a crash would: no destructors, no atexit
      },
      "");
  std::ifstream in(note);
  std::string dir;
  std::string url_base;
  std::getline(in, dir);
  std::getline(in, url_base);
  fs::remove(note);
  ASSERT_FALSE(dir.empty());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (fs::exists(dir) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_FALSE(fs::exists(dir)) << dir;
  EXPECT_FALSE(Answers(url_base)) << url_base;
}

TEST(StopAndRemoveTest, RefusesDirectoriesThatAreNotServers) {
  const fs::path dir = fs::temp_directory_path() / ("not-a-server-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string error;
  EXPECT_FALSE(PostgresServer::StopAndRemove(dir, &error));
  EXPECT_NE(error.find("not a PostgresServer directory"), std::string::npos) << error;
  EXPECT_TRUE(fs::exists(dir));
  fs::remove_all(dir);
}

class SharedPostgresTest : public ::testing::Test {
 protected:
  void SetUp() override { SIGHTLINE_REQUIRE_POSTGRES(); }
};

TEST_F(SharedPostgresTest, CreatesFreshDatabasesOnOneServer) {
  SharedPostgresServer* shared = SharedPostgres();
  ASSERT_TRUE(shared->ok()) << shared->error();
  EXPECT_EQ(SharedPostgres(), shared);
  const std::string first = shared->CreateDatabase();
  const std::string second = shared->CreateDatabase();
  ASSERT_FALSE(first.empty());
  ASSERT_FALSE(second.empty());
  EXPECT_NE(first, second);
  EXPECT_TRUE(first.starts_with(shared->url_base() + "/"));
  EXPECT_EQ(Query(first, "SELECT current_database()"), DatabaseName(first));
  EXPECT_EQ(Query(second, "SELECT count(*) FROM pg_tables WHERE schemaname = 'public'"), "0");
}

// Under ctest the `postgres` fixture's server is shared; by hand, or when the
// fixture is left out, the process starts its own.
TEST_F(SharedPostgresTest, UsesTheFixtureServerWhenThereIsOne) {
  SharedPostgresServer* shared = SharedPostgres();
  ASSERT_TRUE(shared->ok()) << shared->error();
  const char* file = std::getenv("SIGHTLINE_TEST_POSTGRES_URL_FILE");
  std::string fixture_url;
  if (file != nullptr) std::getline(std::ifstream(file), fixture_url);
  if (fixture_url.empty()) {
    EXPECT_FALSE(shared->external());
  } else {
    EXPECT_TRUE(shared->external());
    EXPECT_EQ(shared->url_base(), fixture_url);
  }
}

// The databases of a test are dropped when it ends; seen by the next test
// when both run in one process (not under ctest, which runs one per process).
std::string* database_of_first_test = new std::string;

TEST_F(SharedPostgresTest, DropsTheDatabasesOfATestWhenItEnds1) {
  *database_of_first_test = DatabaseName(SharedPostgres()->CreateDatabase());
  ASSERT_FALSE(database_of_first_test->empty());
}

TEST_F(SharedPostgresTest, DropsTheDatabasesOfATestWhenItEnds2) {
  if (database_of_first_test->empty()) GTEST_SKIP() << "needs ...Ends1 in the same process";
  EXPECT_EQ(
      Query(SharedPostgres()->url_base() + "/postgres",
            "SELECT count(*) FROM pg_database WHERE datname = '" + *database_of_first_test + "'"),
      "0");
}

}  // namespace
}  // namespace sightline::testing
