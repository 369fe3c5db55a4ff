#include "tests/support/postgres_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <system_error>
#include <thread>

extern char** environ;

namespace sightline::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr char kServerUser[] = "postgres";    // the OS user, when we are root
constexpr char kDatabaseUser[] = "postgres";  // the superuser initdb makes
constexpr char kMarker[] = "sightline-postgres-server";

double MillisSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Fills *error, or fails the current test if there is nowhere to put it.
void Report(std::string* error, const std::string& message) {
  if (error != nullptr) {
    *error = message;
  } else {
    ADD_FAILURE() << message;
  }
}

bool IsExecutable(const fs::path& path) { return access(path.c_str(), X_OK) == 0; }

bool HasServerBinaries(const fs::path& dir) {
  return IsExecutable(dir / "initdb") && IsExecutable(dir / "pg_ctl") &&
         IsExecutable(dir / "postgres");
}

std::vector<fs::path> PathDirs() {
  std::vector<fs::path> dirs;
  const char* path = std::getenv("PATH");
  std::stringstream stream(path != nullptr ? path : "");
  for (std::string dir; std::getline(stream, dir, ':');) {
    if (!dir.empty()) dirs.emplace_back(dir);
  }
  return dirs;
}

fs::path FindBinDir() {
  if (const char* dir = std::getenv("SIGHTLINE_POSTGRES_BINDIR"); dir != nullptr && *dir != '\0') {
    return HasServerBinaries(dir) ? fs::path(dir) : fs::path();
  }
  // Debian keeps the server out of $PATH, one directory per major version.
  std::error_code ec;
  fs::path best;
  int best_version = -1;
  for (const fs::directory_entry& entry : fs::directory_iterator("/usr/lib/postgresql", ec)) {
    const std::string name = entry.path().filename().string();
    char* end = nullptr;
    const long version = std::strtol(name.c_str(), &end, 10);
    if (end == name.c_str() || *end != '\0') continue;
    if (version > best_version && HasServerBinaries(entry.path() / "bin")) {
      best = entry.path() / "bin";
      best_version = static_cast<int>(version);
    }
  }
  if (!best.empty()) return best;
  for (const fs::path& dir : PathDirs()) {
    if (HasServerBinaries(dir)) return dir;
  }
  return {};
}

fs::path FindRunuser() {
  for (const fs::path& dir : {fs::path("/usr/sbin"), fs::path("/sbin"), fs::path("/usr/bin")}) {
    if (IsExecutable(dir / "runuser")) return dir / "runuser";
  }
  for (const fs::path& dir : PathDirs()) {
    if (IsExecutable(dir / "runuser")) return dir / "runuser";
  }
  return {};
}

bool RunningAsRoot() { return geteuid() == 0; }

struct Installation {
  fs::path bin_dir;
  fs::path runuser;  // set when we are root
  uid_t uid = 0;     // of kServerUser, when we are root
  gid_t gid = 0;
  std::string why_not;  // empty if usable
};

const Installation& FindInstallation() {
  static const Installation installation = [] {
    Installation found;
    found.bin_dir = FindBinDir();
    if (found.bin_dir.empty()) {
      found.why_not =
          "no PostgreSQL server binaries (initdb, pg_ctl, postgres) in "
          "$SIGHTLINE_POSTGRES_BINDIR, /usr/lib/postgresql/*/bin or $PATH";
      return found;
    }
    if (RunningAsRoot()) {
      const passwd* user = getpwnam(kServerUser);
      found.runuser = FindRunuser();
      if (user == nullptr) {
        found.why_not = std::string(
                            "running as root, and PostgreSQL refuses root, but there is "
                            "no user '") +
                        kServerUser + "' to run it as";
      } else if (found.runuser.empty()) {
        found.why_not = "running as root, and PostgreSQL refuses root, but runuser is missing";
      } else {
        found.uid = user->pw_uid;
        found.gid = user->pw_gid;
      }
    }
    return found;
  }();
  return installation;
}

// `argv` run as the user the server runs as.
std::vector<std::string> AsServerUser(std::vector<std::string> argv) {
  const Installation& installation = FindInstallation();
  if (!RunningAsRoot()) return argv;
  std::vector<std::string> wrapped = {installation.runuser.string(), "-u", kServerUser, "--"};
  wrapped.insert(wrapped.end(), argv.begin(), argv.end());
  return wrapped;
}

void ChownToServerUser(const fs::path& path) {
  if (!RunningAsRoot()) return;
  const Installation& installation = FindInstallation();
  if (chown(path.c_str(), installation.uid, installation.gid) != 0) {
    std::perror(("chown " + path.string()).c_str());
  }
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool WriteFile(const fs::path& path, const std::string& text, std::ios::openmode mode) {
  std::ofstream out(path, std::ios::binary | mode);
  out << text;
  return static_cast<bool>(out.flush());
}

// The last `lines` lines of `text`.
std::string LastLines(const std::string& text, int lines) {
  std::deque<std::string> kept;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    kept.push_back(std::move(line));
    if (static_cast<int>(kept.size()) > lines) kept.pop_front();
  }
  std::string tail;
  for (const std::string& line : kept) tail += line + "\n";
  return tail;
}

std::string FileTail(const fs::path& path, int lines) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return "(no " + path.filename().string() + ")\n";
  return LastLines(ReadFile(path), lines);
}

struct SpawnIo {
  int stdin_fd = -1;  // -1: /dev/null
  fs::path output;    // stdout and stderr appended here; empty: /dev/null
  fs::path cwd;       // empty: inherit
  bool new_session = false;
};

// Starts `argv` (argv[0] a path); the child's pid, or -1 with *error set.
pid_t Spawn(const std::vector<std::string>& argv, const SpawnIo& io, std::string* error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (io.stdin_fd >= 0) {
    posix_spawn_file_actions_adddup2(&actions, io.stdin_fd, 0);
  } else {
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  }
  const std::string output = io.output.empty() ? "/dev/null" : io.output.string();
  posix_spawn_file_actions_addopen(&actions, 1, output.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  if (!io.cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, io.cwd.c_str());

  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  short flags = POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF;
  if (io.new_session) flags |= POSIX_SPAWN_SETSID;
  posix_spawnattr_setflags(&attr, flags);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int signal : {SIGPIPE, SIGINT, SIGTERM, SIGQUIT, SIGHUP, SIGCHLD})
    sigaddset(&defaults, signal);
  posix_spawnattr_setsigdefault(&attr, &defaults);

  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    if (error != nullptr) *error = "cannot run " + argv[0] + ": " + std::strerror(rc);
    return -1;
  }
  return pid;
}

// The exit code of `pid`; -1 if it died of a signal.
int Wait(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs `argv` to its end; its exit code, or -1 with *error set if it could
// not be run or died of a signal.
int Run(const std::vector<std::string>& argv, const SpawnIo& io, std::string* error) {
  const pid_t pid = Spawn(argv, io, error);
  if (pid < 0) return -1;
  const int code = Wait(pid);
  if (code < 0 && error != nullptr) *error = argv[0] + " died of a signal";
  return code;
}

// Stops the server in `dir` after the owner is gone: SIGQUIT (immediate
// shutdown) to the postmaster named in postmaster.pid, SIGKILL if it lingers,
// then removes `dir`. Runs as /bin/sh, so it is safe to start from a
// multithreaded process. $1: dir; $2: "stdin" (fire when stdin reaches EOF,
// i.e. the owner died; exit quietly on a line "disarm") or a pid (fire when
// that process is gone; exit quietly once `dir` is gone).
constexpr char kWatchdogScript[] = R"sh(
dir=$1
watch=$2
if [ "$watch" = stdin ]; then
  while IFS= read -r line; do
    [ "$line" = disarm ] && exit 0
  done
else
  while kill -0 "$watch" 2>/dev/null && [ -d "$dir" ]; do sleep 1; done
fi
[ -f "$dir/sightline-postgres-server" ] || exit 0
pidfile="$dir/data/postmaster.pid"
if [ -f "$pidfile" ]; then
  pid=$(head -n 1 "$pidfile")
  kill -QUIT "$pid" 2>/dev/null
  i=0
  while [ -f "$pidfile" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  [ -f "$pidfile" ] && kill -KILL "$pid" 2>/dev/null
fi
rm -rf "$dir"
)sh";

// Starts the watchdog of `dir`. With watch_pid 0 it watches this process
// through a socket whose other end goes into *fd; else it polls watch_pid.
pid_t StartWatchdog(const fs::path& dir, pid_t watch_pid, int* fd, std::string* error) {
  int fds[2] = {-1, -1};
  SpawnIo io;
  io.new_session = true;  // not killed along with our process group
  if (watch_pid == 0) {
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
      *error = std::string("socketpair: ") + std::strerror(errno);
      return -1;
    }
    io.stdin_fd = fds[1];
  }
  const pid_t pid = Spawn({"/bin/sh", "-c", kWatchdogScript, "sightline-postgres-watchdog",
                           dir.string(), watch_pid == 0 ? "stdin" : std::to_string(watch_pid)},
                          io, error);
  if (watch_pid == 0) {
    close(fds[1]);
    if (pid < 0) {
      close(fds[0]);
    } else {
      *fd = fds[0];
    }
  }
  return pid;
}

// A port for the server: bindable now, and outside the kernel's ephemeral
// range, so no outgoing connection takes it while the server is stopped
// between Stop() and StartAgain().
int PickPort() {
  int low = 32768;
  int high = 60999;
  {
    std::ifstream range("/proc/sys/net/ipv4/ip_local_port_range");
    range >> low >> high;
  }
  int first = 20000;
  int last = low - 1;
  if (last - first < 1000) {
    first = high + 1;
    last = 65535;
  }
  static std::mutex mutex;
  static std::mt19937 rng(static_cast<unsigned>(std::random_device{}() ^ getpid()));
  std::lock_guard<std::mutex> lock(mutex);
  for (int attempt = 0; attempt < 100; ++attempt) {
    int port = 0;  // 0: let the kernel choose
    if (last - first >= 100) port = std::uniform_int_distribution<int>(first, last)(rng);
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return 0;
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = htons(static_cast<uint16_t>(port));
    socklen_t length = sizeof address;
    const bool bound = bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
                       getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
    close(fd);
    if (bound) return ntohs(address.sin_port);
  }
  return 0;
}

// The parent for temp dirs: $TMPDIR and the like, unless we are root and the
// server user could not reach it (e.g. under /root).
fs::path TempBase() {
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec) base = "/tmp";
  if (RunningAsRoot()) {
    for (fs::path dir = fs::absolute(base, ec);; dir = dir.parent_path()) {
      struct stat info;
      if (stat(dir.c_str(), &info) != 0 || (info.st_mode & S_IXOTH) == 0) return "/tmp";
      if (dir == dir.root_path() || dir.empty()) break;
    }
  }
  return base;
}

std::string ConfValue(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    quoted += c;
    if (c == '\'') quoted += c;
  }
  return quoted + "'";
}

bool Ping(const std::string& url_base) {
  return PQping((url_base + "/postgres?connect_timeout=5").c_str()) == PQPING_OK;
}

// `sql` on the database `postgres` of the server at url_base; with
// *sqlstate set to the error's SQLSTATE on failure.
bool ExecOnServer(const std::string& url_base, const std::vector<std::string>& statements,
                  std::string* error, std::string* sqlstate = nullptr) {
  PGconn* conn = PQconnectdb((url_base + "/postgres?connect_timeout=10").c_str());
  if (PQstatus(conn) != CONNECTION_OK) {
    *error = "cannot connect to " + url_base + ": " + PQerrorMessage(conn);
    PQfinish(conn);
    return false;
  }
  bool ok = true;
  for (const std::string& sql : statements) {
    PGresult* result = PQexec(conn, sql.c_str());
    if (PQresultStatus(result) != PGRES_COMMAND_OK && PQresultStatus(result) != PGRES_TUPLES_OK) {
      *error = sql + ": " + PQresultErrorMessage(result);
      if (sqlstate != nullptr) {
        const char* state = PQresultErrorField(result, PG_DIAG_SQLSTATE);
        *sqlstate = state != nullptr ? state : "";
      }
      ok = false;
    }
    PQclear(result);
    if (!ok) break;
  }
  PQfinish(conn);
  return ok;
}

// Creates a new empty database on the server at url_base; its name.
bool CreateNamedDatabase(const std::string& url_base, std::string* name, std::string* error) {
  static std::atomic<int> counter{0};
  static std::mt19937 rng(static_cast<unsigned>(std::random_device{}()));
  for (int attempt = 0; attempt < 5; ++attempt) {
    // Unique while this process lives; a clash with a leftover of a crashed
    // process that had our pid gets a random suffix on the retry.
    std::string candidate = "t" + std::to_string(getpid()) + "_" + std::to_string(++counter);
    if (attempt > 0) {
      static std::mutex mutex;
      std::lock_guard<std::mutex> lock(mutex);
      candidate += "_" + std::to_string(rng() % 1000000);
    }
    std::string sqlstate;
    // template0 is never connected to (template1 may be), and FILE_COPY is
    // twice as fast as the default WAL_LOG for such a small template.
    if (ExecOnServer(url_base,
                     {"CREATE DATABASE " + candidate + " TEMPLATE template0 STRATEGY FILE_COPY"},
                     error, &sqlstate)) {
      *name = candidate;
      return true;
    }
    if (sqlstate != "42P04") return false;  // other than duplicate_database
  }
  return false;
}

std::string UrlBaseOf(int port) {
  return std::string("postgresql://") + kDatabaseUser + "@127.0.0.1:" + std::to_string(port);
}

// Waits until postmaster.pid in `data` is gone, up to `seconds`.
bool WaitForPidFileGone(const fs::path& data, double seconds) {
  const Clock::time_point start = Clock::now();
  std::error_code ec;
  while (fs::exists(data / "postmaster.pid", ec)) {
    if (MillisSince(start) > seconds * 1000) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// Stops whatever server runs on `dir`/data: pg_ctl stop -m `mode`, else
// signals to the postmaster. True if it is gone.
bool StopServerIn(const fs::path& dir, const std::string& mode, std::string* error) {
  const fs::path data = dir / "data";
  std::error_code ec;
  if (!fs::exists(data / "postmaster.pid", ec)) return true;
  SpawnIo io{.output = dir / "pg_ctl.log", .cwd = dir};
  std::string run_error;
  const int code = Run(AsServerUser({(FindInstallation().bin_dir / "pg_ctl").string(), "stop", "-w",
                                     "-t", "30", "-s", "-m", mode, "-D", data.string()}),
                       io, &run_error);
  if (code == 0 && WaitForPidFileGone(data, 5)) return true;
  // pg_ctl could not: signal the postmaster ourselves.
  std::istringstream pid_file(ReadFile(data / "postmaster.pid"));
  long pid = 0;
  pid_file >> pid;
  if (pid > 1) {
    kill(static_cast<pid_t>(pid), SIGQUIT);
    if (!WaitForPidFileGone(data, 10)) {
      kill(static_cast<pid_t>(pid), SIGKILL);
      // A killed postmaster leaves its pid file; its backends exit on their own.
      fs::remove(data / "postmaster.pid", ec);
    }
  }
  if (error != nullptr) {
    *error = "pg_ctl stop -m " + mode + " failed (exit " + std::to_string(code) + ") " + run_error +
             "\n" + FileTail(dir / "pg_ctl.log", 10);
  }
  return !fs::exists(data / "postmaster.pid", ec);
}

}  // namespace

bool PostgresAvailable(std::string* why) {
  const Installation& installation = FindInstallation();
  if (why != nullptr) *why = installation.why_not;
  return installation.why_not.empty();
}

fs::path PostgresBinDir() { return FindInstallation().bin_dir; }

bool PostgresRequired() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

// --- PostgresServer ---------------------------------------------------------

std::unique_ptr<PostgresServer> PostgresServer::Start(std::string* error) {
  return Start(Options{}, error);
}

std::unique_ptr<PostgresServer> PostgresServer::Start(const Options& options, std::string* error) {
  std::string why;
  if (!PostgresAvailable(&why)) {
    Report(error, "PostgreSQL not available: " + why);
    return nullptr;
  }
  const Installation& installation = FindInstallation();
  std::unique_ptr<PostgresServer> server(new PostgresServer());
  server->owner_pid_ = getpid();

  std::string pattern = (TempBase() / "sightline-pg-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    Report(error, "mkdtemp " + pattern + ": " + std::strerror(errno));
    return nullptr;
  }
  server->dir_ = pattern;
  const fs::path& dir = server->dir_;
  // Marks the directory as ours, for StopAndRemove and the watchdog.
  WriteFile(dir / kMarker, "", std::ios::trunc);
  ChownToServerUser(dir);

  // From here on a crash of this process (or of ctest) leaves nothing behind.
  std::string watchdog_error;
  server->watchdog_pid_ = StartWatchdog(dir, options.outlive_process ? getppid() : 0,
                                        &server->watchdog_fd_, &watchdog_error);
  if (server->watchdog_pid_ < 0) {
    Report(error, "cannot start the watchdog: " + watchdog_error);
    return nullptr;
  }

  const Clock::time_point initdb_start = Clock::now();
  std::string run_error;
  const int initdb = Run(
      AsServerUser({(installation.bin_dir / "initdb").string(), "-D", (dir / "data").string(), "-A",
                    "trust", "-U", kDatabaseUser, "-E", "UTF8", "--locale=C", "--no-sync"}),
      SpawnIo{.output = dir / "initdb.log", .cwd = dir}, &run_error);
  server->timings_.initdb_ms = MillisSince(initdb_start);
  if (initdb != 0) {
    Report(error, "initdb failed (exit " + std::to_string(initdb) + ") " + run_error + "\n" +
                      FileTail(dir / "initdb.log", 20));
    return nullptr;
  }
  // Our settings live in their own file, rewritten for each port we try.
  WriteFile(dir / "data" / "postgresql.conf", "\ninclude 'sightline.conf'\n", std::ios::app);

  std::string start_error;
  for (int attempt = 0; attempt < 5; ++attempt) {
    server->port_ = PickPort();
    if (server->port_ == 0) {
      Report(error, "no free TCP port on 127.0.0.1");
      return nullptr;
    }
    const fs::path conf = dir / "data" / "sightline.conf";
    WriteFile(conf,
              "port = " + std::to_string(server->port_) +
                  "\n"
                  "listen_addresses = '127.0.0.1'\n"
                  "unix_socket_directories = " +
                  ConfValue(dir.string()) +
                  "\n"
                  "max_connections = 200\n"
                  // Speed over durability: a throwaway server. What is
                  // committed still survives a crash of the server (Kill()),
                  // only not one of the machine. (synchronous_commit = off
                  // would lose the last commits on Kill(), and gains nothing
                  // measurable once fsync is off: a commit is then a write()
                  // to the page cache.)
                  "fsync = off\n"
                  "full_page_writes = off\n"
                  // Nothing to gain in tests, and it wakes up for every database.
                  "autovacuum = off\n",
              std::ios::trunc);
    ChownToServerUser(conf);
    const std::uintmax_t log_offset = [&] {
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(dir / "postgres.log", ec);
      return ec ? 0 : size;
    }();
    if (server->StartServer(&start_error)) break;
    const std::string log = ReadFile(dir / "postgres.log");
    const bool port_taken = log.find("Address already in use", log_offset) != std::string::npos;
    if (!port_taken || attempt == 4) {
      Report(error, start_error);
      return nullptr;
    }
  }
  server->outlive_process_ = options.outlive_process;
  if (options.outlive_process) server->DisarmWatchdog();  // the pid watchdog stays
  return server;
}

bool PostgresServer::StopAndRemove(const fs::path& dir, std::string* error) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;
  if (!fs::exists(dir / kMarker, ec)) {
    Report(error, dir.string() + " is not a PostgresServer directory; left alone");
    return false;
  }
  std::string why;
  if (PostgresAvailable(&why)) {
    std::string stop_error;
    if (!StopServerIn(dir, "fast", &stop_error)) {
      Report(error, "cannot stop the server in " + dir.string() + ": " + stop_error);
      return false;
    }
  }
  fs::remove_all(dir, ec);
  if (ec) {
    Report(error, "cannot remove " + dir.string() + ": " + ec.message());
    return false;
  }
  return true;
}

PostgresServer::~PostgresServer() {
  if (getpid() != owner_pid_) return;  // a fork()ed child: not ours to stop
  if (outlive_process_) return;
  if (!dir_.empty()) {
    std::string ignored;
    StopServerIn(dir_, "immediate", &ignored);  // the data is removed anyway
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  DisarmWatchdog();
}

void PostgresServer::DisarmWatchdog() {
  if (watchdog_fd_ < 0) return;
  static constexpr char kDisarm[] = "disarm\n";
  [[maybe_unused]] const ssize_t sent =
      send(watchdog_fd_, kDisarm, sizeof kDisarm - 1, MSG_NOSIGNAL);
  close(watchdog_fd_);
  watchdog_fd_ = -1;
  if (watchdog_pid_ > 0) Wait(watchdog_pid_);
  watchdog_pid_ = 0;
}

std::string PostgresServer::UrlBase() const { return UrlBaseOf(port_); }

std::string PostgresServer::Url(const std::string& database) const {
  return UrlBase() + "/" + database;
}

std::string PostgresServer::CreateDatabase(std::string* error) {
  std::string name;
  std::string create_error;
  if (!CreateNamedDatabase(UrlBase(), &name, &create_error)) {
    Report(error, "CREATE DATABASE failed: " + create_error);
    return "";
  }
  return Url(name);
}

bool PostgresServer::PgCtl(const std::vector<std::string>& args, std::string* error) {
  std::vector<std::string> argv = {(FindInstallation().bin_dir / "pg_ctl").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.insert(argv.end(), {"-D", (dir_ / "data").string()});
  std::string run_error;
  const int code =
      Run(AsServerUser(argv), SpawnIo{.output = dir_ / "pg_ctl.log", .cwd = dir_}, &run_error);
  if (code == 0) return true;
  *error = "pg_ctl " + args[0] + " failed (exit " + std::to_string(code) + ") " + run_error +
           "\npg_ctl: " + FileTail(dir_ / "pg_ctl.log", 5) + "server log (" +
           (dir_ / "postgres.log").string() + "):\n" + LogTail(20);
  return false;
}

bool PostgresServer::StartServer(std::string* error) {
  const Clock::time_point start = Clock::now();
  if (!PgCtl({"start", "-w", "-t", "60", "-s", "-l", (dir_ / "postgres.log").string()}, error)) {
    return false;
  }
  // pg_ctl -w waited for "ready"; make sure it answers on TCP, as tests connect.
  while (!Ping(UrlBase())) {
    if (MillisSince(start) > 30000) {
      *error = "the server on port " + std::to_string(port_) +
               " does not accept connections after 30 s; server log:\n" + LogTail(20);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  timings_.start_ms = MillisSince(start);
  running_ = true;
  return true;
}

bool PostgresServer::Stop(std::string* error) {
  std::string stop_error;
  if (!PgCtl({"stop", "-w", "-t", "60", "-s", "-m", "fast"}, &stop_error)) {
    Report(error, stop_error);
    return false;
  }
  running_ = false;
  return true;
}

bool PostgresServer::Kill(std::string* error) {
  std::string stop_error;
  if (!PgCtl({"stop", "-w", "-t", "60", "-s", "-m", "immediate"}, &stop_error)) {
    Report(error, stop_error);
    return false;
  }
  running_ = false;
  return true;
}

bool PostgresServer::SignalAll(int signal, std::string* error) {
  std::ifstream pid_file(dir_ / "data" / "postmaster.pid");
  pid_t postmaster = 0;
  if (!(pid_file >> postmaster) || postmaster <= 0) {
    Report(error, "no postmaster.pid in " + (dir_ / "data").string());
    return false;
  }
  std::vector<pid_t> pids = {postmaster};
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    std::getline(stat, line);
    // pid (comm) state ppid ...: the command may hold spaces, its ')' ends it.
    const size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 1));
    std::string state;
    pid_t parent = 0;
    if (rest >> state >> parent && parent == postmaster) pids.push_back(std::stoi(name));
  }
  for (const pid_t pid : pids) {
    if (kill(pid, signal) != 0 && errno != ESRCH) {
      Report(error, "kill " + std::to_string(pid) + ": " + std::strerror(errno));
      return false;
    }
  }
  return true;
}

bool PostgresServer::StartAgain(std::string* error) {
  std::string start_error;
  if (!StartServer(&start_error)) {
    Report(error, start_error);
    return false;
  }
  return true;
}

std::string PostgresServer::LogTail(int lines) const {
  return FileTail(dir_ / "postgres.log", lines);
}

// --- SharedPostgres ---------------------------------------------------------

namespace {

// Drops the databases a test made once it has ended (its fixture, and with
// it any store, is destroyed by then).
class DropAtTestEnd : public ::testing::EmptyTestEventListener {
 public:
  explicit DropAtTestEnd(SharedPostgresServer* shared) : shared_(shared) {}
  void OnTestEnd(const ::testing::TestInfo&) override { shared_->DropTestDatabases(); }

 private:
  SharedPostgresServer* shared_;
};

std::string Trimmed(std::string text) {
  const auto is_space = [](unsigned char c) { return std::isspace(c) != 0; };
  text.erase(std::find_if_not(text.rbegin(), text.rend(), is_space).base(), text.end());
  text.erase(text.begin(), std::find_if_not(text.begin(), text.end(), is_space));
  while (!text.empty() && text.back() == '/') text.pop_back();
  return text;
}

}  // namespace

SharedPostgresServer::SharedPostgresServer() : owner_pid_(getpid()) {
  if (const char* base = std::getenv("SIGHTLINE_TEST_POSTGRES_URL_BASE");
      base != nullptr && *base != '\0') {
    url_base_ = Trimmed(base);
    external_ = true;
    if (!Ping(url_base_)) {
      error_ = "no PostgreSQL server answers at $SIGHTLINE_TEST_POSTGRES_URL_BASE=" + url_base_;
      url_base_.clear();
    }
    return;
  }
  if (const char* file = std::getenv("SIGHTLINE_TEST_POSTGRES_URL_FILE");
      file != nullptr && *file != '\0') {
    std::error_code ec;
    if (fs::exists(file, ec)) {
      const std::string base = Trimmed(ReadFile(file));
      if (!base.empty() && Ping(base)) {
        url_base_ = base;
        external_ = true;
        return;
      }
      std::cerr << "SharedPostgres: no server answers at " << base << " (from " << file
                << ", a leftover?); starting one of our own\n";
    }
  }
  own_ = PostgresServer::Start(&error_);
  if (own_ != nullptr) url_base_ = own_->UrlBase();
}

SharedPostgresServer::~SharedPostgresServer() {
  if (getpid() != owner_pid_) {
    (void)own_.release();  // a fork()ed child: the server is the parent's
    return;
  }
  // Our own server goes with all its databases; the fixture's lives on.
  if (external_) {
    DropAll(test_databases_);
    DropAll(other_databases_);
  }
}

std::string SharedPostgresServer::Url(const std::string& database) const {
  return url_base_ + "/" + database;
}

std::string SharedPostgresServer::CreateDatabase() {
  if (!ok()) {
    ADD_FAILURE() << "no PostgreSQL server for this test: " << error_;
    return "";
  }
  std::string name;
  std::string error;
  if (!CreateNamedDatabase(url_base_, &name, &error)) {
    ADD_FAILURE() << "CREATE DATABASE failed: " << error;
    return "";
  }
  std::lock_guard<std::mutex> lock(mutex_);
  ::testing::UnitTest* unit_test = ::testing::UnitTest::GetInstance();
  if (unit_test->current_test_info() != nullptr) {
    test_databases_.push_back(name);
    if (!listening_) {
      unit_test->listeners().Append(new DropAtTestEnd(this));  // owned by gtest
      listening_ = true;
    }
  } else {
    other_databases_.push_back(name);
  }
  return Url(name);
}

void SharedPostgresServer::DropTestDatabases() {
  std::vector<std::string> names;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    names.swap(test_databases_);
  }
  DropAll(names);
}

void SharedPostgresServer::DropAll(std::vector<std::string>& names) {
  if (names.empty() || url_base_.empty()) return;
  std::vector<std::string> statements;
  for (const std::string& name : names) {
    // FORCE: a connection a test leaked does not keep its database alive.
    statements.push_back("DROP DATABASE IF EXISTS " + name + " WITH (FORCE)");
  }
  std::string error;
  if (!ExecOnServer(url_base_, statements, &error)) {
    std::cerr << "SharedPostgres: cannot drop a test database: " << error << "\n";
  }
  names.clear();
}

SharedPostgresServer* SharedPostgres() {
  static SharedPostgresServer shared;
  return &shared;
}

}  // namespace sightline::testing
