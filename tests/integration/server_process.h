#pragma once
// Child processes for the integration tests: the real `sightlined` on a free
// port with its own SQLite file (or a given store), and runs of the real
// `sightline` CLI.
//
// Every wait is bounded, and every child still running when its owner is
// destroyed is killed with SIGKILL and reaped, so a failing test can neither
// hang nor leave a server behind.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace sightline::integration {

using Seconds = std::chrono::duration<double>;

// A fresh directory under $TMPDIR, removed with everything in it.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// How a child ended: exit code, or the signal that killed it.
struct ExitStatus {
  bool exited = false;  // normal exit; `code` is valid
  int code = -1;
  int signal = 0;  // when killed by a signal
  friend bool operator==(const ExitStatus&, const ExitStatus&) = default;
  static ExitStatus Code(int code) { return {true, code, 0}; }
};
std::string Describe(const ExitStatus& status);

std::string ReadFileText(const std::filesystem::path& path);

// One spawned child: stdin from /dev/null, stdout and stderr to files.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& stdout_path,
               const std::filesystem::path& stderr_path);
  ~ChildProcess();  // SIGKILL and reap if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();                                   // reaps it if it ended
  std::optional<ExitStatus> Wait(Seconds timeout);  // nullopt: still running after `timeout`
  void Signal(int signal);
  // SIGKILL and reap.
  ExitStatus Kill();
  std::optional<ExitStatus> status() const { return status_; }

 private:
  bool Reap(bool block);
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
};

struct CliResult {
  ExitStatus status;
  std::string out;
  std::string err;
  int code() const { return status.exited ? status.code : -1; }
};

// Runs a program to its end (killed after `timeout`, which fails the run with
// signal SIGKILL) and returns what it printed.
CliResult RunProgram(const std::vector<std::string>& argv, const std::filesystem::path& work_dir,
                     Seconds timeout = Seconds(120));

// The real sightlined.
class ServerProcess {
 public:
  struct Options {
    std::filesystem::path dir;      // log files go here
    std::filesystem::path db_path;  // the SQLite store
    std::vector<std::string> extra_args;
    int port = 0;                 // 0: a free one
    Seconds startup_timeout{90};  // sanitizer builds start slowly
    std::string store_url = {};   // another store instead of db_path (postgresql://...)
    std::string listen_host = "127.0.0.1";  // "0.0.0.0": all interfaces; address() stays loopback
  };

  // Starts the server and waits until it logs startup.serving; throws
  // std::runtime_error (with the log) if it does not.
  explicit ServerProcess(Options options);
  ~ServerProcess();  // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  int http_port() const { return http_port_; }  // 0 without --http-listen
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  pid_t pid() const { return child_->pid(); }
  bool running() { return child_->running(); }

  // SIGTERM, then wait at most `timeout`; nullopt if it is still running.
  std::optional<ExitStatus> Terminate(Seconds timeout);
  ExitStatus Kill();
  std::optional<ExitStatus> Wait(Seconds timeout) { return child_->Wait(timeout); }

  // Everything the server wrote to stderr so far.
  std::string LogText() const;
  // The JSON log records with this "event", in order.
  std::vector<std::string> LogLines(const std::string& event) const;
  // Polls the log until a line contains every one of `needles`.
  bool WaitForLog(const std::vector<std::string>& needles, Seconds timeout) const;

 private:
  Options options_;
  std::filesystem::path log_path_;
  std::unique_ptr<ChildProcess> child_;
  int port_ = 0;
  int http_port_ = 0;
};

// Polls `condition` every few milliseconds until it holds or `timeout` passes.
template <typename Condition>
bool PollUntil(Condition condition, Seconds timeout,
               std::chrono::milliseconds interval = std::chrono::milliseconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (condition()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(interval);
  }
}

}  // namespace sightline::integration
