#include "tests/integration/server_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "tests/support/build_paths.h"

extern char** environ;

namespace sightline::integration {
namespace {

using testing::SightlinedProgram;

namespace fs = std::filesystem;

std::atomic<int> file_counter{0};

std::string UniqueName(const std::string& stem, const std::string& suffix) {
  return stem + "-" + std::to_string(file_counter++) + suffix;
}

std::optional<nlohmann::json> ParseJsonLine(const std::string& line) {
  if (line.empty() || line.front() != '{') return std::nullopt;
  auto record = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (record.is_discarded() || !record.is_object()) return std::nullopt;
  return record;
}

}  // namespace

TempDir::TempDir() {
  std::string pattern = (fs::temp_directory_path() / "sightline-it-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error(std::string("mkdtemp failed: ") + std::strerror(errno));
  }
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

std::string Describe(const ExitStatus& status) {
  if (status.exited) return "exit code " + std::to_string(status.code);
  if (status.signal != 0) return std::string("killed by signal ") + strsignal(status.signal);
  return "not ended";
}

std::string ReadFileText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const fs::path& stdout_path,
                           const fs::path& stderr_path) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess: empty argv");
  std::vector<char*> args;
  for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  // The child starts with no blocked signals and default dispositions,
  // whatever the test process (or gRPC in it) changed.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int s : {SIGPIPE, SIGTERM, SIGINT, SIGHUP, SIGCHLD}) sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  const int error = posix_spawn(&pid_, args[0], &actions, &attributes, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (error != 0) {
    pid_ = -1;
    throw std::runtime_error("posix_spawn " + argv[0] + ": " + std::strerror(error));
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) Kill();
}

bool ChildProcess::Reap(bool block) {
  if (status_) return true;
  int raw = 0;
  pid_t done;
  do {
    done = waitpid(pid_, &raw, block ? 0 : WNOHANG);
  } while (done < 0 && errno == EINTR);
  if (done != pid_) return false;
  ExitStatus status;
  if (WIFEXITED(raw)) {
    status.exited = true;
    status.code = WEXITSTATUS(raw);
  } else if (WIFSIGNALED(raw)) {
    status.signal = WTERMSIG(raw);
  }
  status_ = status;
  return true;
}

bool ChildProcess::running() { return !Reap(false); }

std::optional<ExitStatus> ChildProcess::Wait(Seconds timeout) {
  if (PollUntil([&] { return Reap(false); }, timeout, std::chrono::milliseconds(5))) return status_;
  return std::nullopt;
}

void ChildProcess::Signal(int signal) {
  if (!status_) kill(pid_, signal);
}

ExitStatus ChildProcess::Kill() {
  if (!status_) {
    kill(pid_, SIGKILL);
    Reap(true);  // SIGKILL cannot be caught, so this returns
  }
  return *status_;
}

CliResult RunProgram(const std::vector<std::string>& argv, const fs::path& work_dir,
                     Seconds timeout) {
  const fs::path out = work_dir / UniqueName("out", ".txt");
  const fs::path err = work_dir / UniqueName("err", ".txt");
  ChildProcess child(argv, out, err);
  CliResult result;
  if (auto status = child.Wait(timeout)) {
    result.status = *status;
  } else {
    result.status = child.Kill();
  }
  result.out = ReadFileText(out);
  result.err = ReadFileText(err);
  if (!result.status.exited) {
    result.err += "\n[integration test: " + argv[0] + " " + Describe(result.status) + "]\n";
  }
  return result;
}

ServerProcess::ServerProcess(Options options) : options_(std::move(options)) {
  log_path_ = options_.dir / UniqueName("sightlined", ".log");
  std::vector<std::string> argv = {SightlinedProgram(),
                                   "--listen",
                                   options_.listen_host + ":" + std::to_string(options_.port),
                                   "--store",
                                   options_.store_url.empty()
                                       ? "sqlite://" + fs::absolute(options_.db_path).string()
                                       : options_.store_url,
                                   "--log-format",
                                   "json"};
  argv.insert(argv.end(), options_.extra_args.begin(), options_.extra_args.end());
  child_ = std::make_unique<ChildProcess>(argv, options_.dir / UniqueName("sightlined", ".out"),
                                          log_path_);
  const bool started = PollUntil(
      [&] {
        for (const std::string& line : LogLines("startup.serving")) {
          const auto record = ParseJsonLine(line);
          port_ = record->value("port", 0);
          http_port_ = record->value("http_port", 0);
          if (port_ > 0) return true;
        }
        return !child_->running();
      },
      options_.startup_timeout);
  if (!started || port_ <= 0) {
    const std::string why = child_->running() ? "did not log startup.serving in time"
                                              : "exited (" + Describe(*child_->status()) + ")";
    child_->Kill();
    throw std::runtime_error("sightlined " + why + "; its log:\n" + LogText());
  }
}

ServerProcess::~ServerProcess() = default;

std::optional<ExitStatus> ServerProcess::Terminate(Seconds timeout) {
  child_->Signal(SIGTERM);
  return child_->Wait(timeout);
}

ExitStatus ServerProcess::Kill() { return child_->Kill(); }

std::string ServerProcess::LogText() const { return ReadFileText(log_path_); }

std::vector<std::string> ServerProcess::LogLines(const std::string& event) const {
  std::vector<std::string> lines;
  std::istringstream in(LogText());
  std::string line;
  // A line still being written has no newline yet; getline returns it with
  // eof set, and its JSON does not parse, so it is skipped until complete.
  while (std::getline(in, line)) {
    auto record = ParseJsonLine(line);
    if (record && record->value("event", "") == event) lines.push_back(line);
  }
  return lines;
}

bool ServerProcess::WaitForLog(const std::vector<std::string>& needles, Seconds timeout) const {
  return PollUntil(
      [&] {
        std::istringstream in(LogText());
        std::string line;
        while (std::getline(in, line)) {
          bool all = true;
          for (const auto& needle : needles) all = all && line.find(needle) != std::string::npos;
          if (all) return true;
        }
        return false;
      },
      timeout);
}

}  // namespace sightline::integration
