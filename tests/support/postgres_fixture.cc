// sightline_test_postgres: one PostgreSQL server for a whole ctest run (the
// CTest fixture `postgres`, see CMakeLists.txt), so the many small test
// processes only create databases instead of starting servers.
//
//   sightline_test_postgres start DIR   starts a server; writes its URL base
//                                       (postgresql://postgres@127.0.0.1:PORT)
//                                       to DIR/url, its directory to DIR/server
//   sightline_test_postgres stop DIR    stops it and removes it and those files
//
// The server outlives `start`; it stops at `stop` or, should the run be
// aborted before that, when the parent of `start` (ctest) exits. A `start`
// also cleans up after an earlier run that never got to `stop`.
// Without PostgreSQL installed, `start` writes no DIR/url and succeeds, so
// the tests run (and skip what needs PostgreSQL), except under CI=true.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>

#include "tests/support/postgres_server.h"

namespace {

namespace fs = std::filesystem;
using sightline::testing::PostgresServer;

std::string ReadLine(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

bool WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp, std::ios::trunc);
    out << text << "\n";
    if (!out.flush()) return false;
  }
  std::error_code ec;
  fs::rename(temp, path, ec);
  return !ec;
}

// Stops the server DIR/server names, if any, and forgets it.
bool StopRecorded(const fs::path& dir) {
  std::error_code ec;
  fs::remove(dir / "url", ec);  // first: no test may pick up a dying server
  const fs::path server_file = dir / "server";
  if (!fs::exists(server_file, ec)) return true;
  const std::string server_dir = ReadLine(server_file);
  std::string error;
  if (!server_dir.empty() && !PostgresServer::StopAndRemove(server_dir, &error)) {
    std::cerr << "sightline_test_postgres: " << error << "\n";
    return false;
  }
  fs::remove(server_file, ec);
  return true;
}

int Start(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::cerr << "sightline_test_postgres: cannot create " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  if (fs::exists(dir / "server", ec)) {
    std::cout << "postgres fixture: stopping the server of an earlier run that did not stop it\n";
    StopRecorded(dir);
  }
  fs::remove(dir / "url", ec);

  std::string why;
  if (!sightline::testing::PostgresAvailable(&why)) {
    if (sightline::testing::PostgresRequired()) {
      std::cerr << "postgres fixture: PostgreSQL is required under CI=true: " << why << "\n";
      return 1;
    }
    std::cout << "postgres fixture: PostgreSQL not available (" << why
              << "); tests that need it skip\n";
    return 0;
  }
  std::string error;
  std::unique_ptr<PostgresServer> server =
      PostgresServer::Start(PostgresServer::Options{.outlive_process = true}, &error);
  if (server == nullptr) {
    std::cerr << "postgres fixture: cannot start PostgreSQL: " << error << "\n";
    return 1;
  }
  // The directory first: a `stop` finds the server even if we die now.
  if (!WriteAtomically(dir / "server", server->dir().string()) ||
      !WriteAtomically(dir / "url", server->UrlBase())) {
    std::cerr << "postgres fixture: cannot write to " << dir << "\n";
    PostgresServer::StopAndRemove(server->dir(), &error);
    return 1;
  }
  std::printf("postgres fixture: %s in %s (initdb %.0f ms, start %.0f ms)\n",
              server->UrlBase().c_str(), server->dir().c_str(), server->timings().initdb_ms,
              server->timings().start_ms);
  return 0;
}

int Stop(const fs::path& dir) {
  if (!StopRecorded(dir)) return 1;
  std::cout << "postgres fixture: stopped\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "start") return Start(argv[2]);
  if (argc == 3 && std::string(argv[1]) == "stop") return Stop(argv[2]);
  std::cerr << "usage: sightline_test_postgres start|stop DIR\n";
  return 2;
}
