#pragma once
// PostgreSQL for tests: a throwaway server (PostgresServer) and the one a
// test process shares (SharedPostgres()).
//
// PostgresServer::Start() runs initdb into a fresh temp dir and starts the
// server on 127.0.0.1 and a free port, tuned for speed (fsync and full-page
// writes off: a crash of the machine may lose it; a crash of the server,
// Kill(), loses nothing committed). As root it runs initdb/pg_ctl as the `postgres` user (they
// refuse root). It is stopped and removed by its destructor and, should the
// process die without running destructors, by a watchdog process.
//
// SharedPostgres() is for tests that only need fresh databases: under ctest
// it is the one server of the whole run (the `postgres` CTest fixture, see
// tests/support/CMakeLists.txt); run by hand, the test process starts its own
// on first use and stops it at exit. Tests that stop or restart the server
// must use a PostgresServer of their own.
//
// Without PostgreSQL installed, tests skip:
//   void SetUp() override { SIGHTLINE_REQUIRE_POSTGRES(); ... }
// except under CI=true, where they fail: CI must not pass by skipping.
//
// Errors: a function that takes `std::string* error` fills it and returns
// false / "" / nullptr; passed nullptr, it records a failure of the current
// gtest test instead (with the tail of the server log where that helps).

#include <gtest/gtest.h>
#include <sys/types.h>

#include <csignal>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace sightline::testing {

// Whether initdb, pg_ctl and postgres were found ($SIGHTLINE_POSTGRES_BINDIR,
// else the newest /usr/lib/postgresql/*/bin, else $PATH) and, as root, the
// `postgres` user and runuser; if not, false and the reason in *why.
bool PostgresAvailable(std::string* why = nullptr);
// The directory holding initdb, pg_ctl and postgres; empty if none.
std::filesystem::path PostgresBinDir();
// CI=true: then missing PostgreSQL fails the tests that need it.
bool PostgresRequired();

class PostgresServer {
 public:
  struct Options {
    // false: the server is stopped and its directory removed when this
    // object is destroyed, or when this process dies (a watchdog).
    // true (the ctest fixture): it keeps running after this object and this
    // process are gone, until StopAndRemove(dir()) or until the parent of
    // this process (ctest) exits.
    bool outlive_process = false;
  };
  struct Timings {
    double initdb_ms = 0;
    double start_ms = 0;  // pg_ctl start until it accepts connections
  };

  static std::unique_ptr<PostgresServer> Start(std::string* error = nullptr);
  static std::unique_ptr<PostgresServer> Start(const Options& options, std::string* error);
  // Stops a server left running in `dir` (the dir() of an outlive_process
  // server) and removes `dir`. True if nothing is left.
  static bool StopAndRemove(const std::filesystem::path& dir, std::string* error);

  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  int port() const { return port_; }
  // The temp dir: data/ (the cluster), the logs and the unix socket.
  const std::filesystem::path& dir() const { return dir_; }
  // "postgresql://postgres@127.0.0.1:PORT" (no database).
  std::string UrlBase() const;
  // "postgresql://postgres@127.0.0.1:PORT/<database>".
  std::string Url(const std::string& database) const;
  // A new, uniquely named, empty database; its URL.
  std::string CreateDatabase(std::string* error = nullptr);

  // pg_ctl stop -m fast: clients are disconnected, a clean shutdown.
  bool Stop(std::string* error = nullptr);
  // Starts the stopped (or killed) server again: same data, same port.
  bool StartAgain(std::string* error = nullptr);
  // As a crash would: pg_ctl stop -m immediate (no shutdown checkpoint;
  // StartAgain recovers from the WAL).
  bool Kill(std::string* error = nullptr);
  // SIGSTOP (SIGCONT) to the postmaster and every backend: a hung database,
  // whose sockets stay open and never answer.
  bool Pause(std::string* error = nullptr) { return SignalAll(SIGSTOP, error); }
  bool Resume(std::string* error = nullptr) { return SignalAll(SIGCONT, error); }
  bool running() const { return running_; }

  const Timings& timings() const { return timings_; }
  // The last `lines` lines of the server log.
  std::string LogTail(int lines = 40) const;

 private:
  PostgresServer() = default;
  bool StartServer(std::string* error);
  bool SignalAll(int signal, std::string* error);
  bool PgCtl(const std::vector<std::string>& args, std::string* error);
  void DisarmWatchdog();

  std::filesystem::path dir_;
  int port_ = 0;
  bool running_ = false;
  bool outlive_process_ = false;
  pid_t owner_pid_ = 0;  // a fork()ed child never stops its parent's server
  int watchdog_fd_ = -1;
  pid_t watchdog_pid_ = 0;
  Timings timings_;
};

// A server to create databases on: the ctest run's fixture server if
// $SIGHTLINE_TEST_POSTGRES_URL_BASE is set or $SIGHTLINE_TEST_POSTGRES_URL_FILE
// names a file holding a URL base of a live server, else one this process
// starts on first use and stops at exit.
class SharedPostgresServer {
 public:
  // False if no server could be had; error() says why.
  bool ok() const { return !url_base_.empty(); }
  const std::string& error() const { return error_; }
  // True for the fixture's server, false for this process's own.
  bool external() const { return external_; }
  // "postgresql://postgres@127.0.0.1:PORT"; empty unless ok().
  const std::string& url_base() const { return url_base_; }
  std::string Url(const std::string& database) const;

  // A new, empty database; its URL. It is dropped when the current test
  // ends (or at exit when made outside a test). Failures fail the current
  // test and return "".
  std::string CreateDatabase();

  SharedPostgresServer();  // use SharedPostgres()
  ~SharedPostgresServer();
  SharedPostgresServer(const SharedPostgresServer&) = delete;
  SharedPostgresServer& operator=(const SharedPostgresServer&) = delete;

  // Drops the databases made during the test that just ended.
  void DropTestDatabases();

 private:
  void DropAll(std::vector<std::string>& names);

  std::unique_ptr<PostgresServer> own_;
  std::string url_base_;
  std::string error_;
  bool external_ = false;
  pid_t owner_pid_ = 0;
  std::mutex mutex_;
  bool listening_ = false;
  std::vector<std::string> test_databases_;   // dropped at the end of the test
  std::vector<std::string> other_databases_;  // dropped at exit
};

// The process-wide shared server, started on first use; never null (check
// ok() or just call CreateDatabase(), which fails the test if needed).
SharedPostgresServer* SharedPostgres();

}  // namespace sightline::testing

// Skips the current test when PostgreSQL is not installed, or fails it under
// CI=true. Returns from the enclosing function: use in SetUp or a TEST body.
#define SIGHTLINE_REQUIRE_POSTGRES()                                                  \
  do {                                                                                \
    std::string sightline_postgres_why;                                               \
    if (!::sightline::testing::PostgresAvailable(&sightline_postgres_why)) {          \
      if (::sightline::testing::PostgresRequired()) {                                 \
        FAIL() << "PostgreSQL is required under CI=true: " << sightline_postgres_why; \
      }                                                                               \
      GTEST_SKIP() << "PostgreSQL not available (" << sightline_postgres_why          \
                   << "); install it (scripts/install-deps) to run this test";        \
    }                                                                                 \
  } while (0)
