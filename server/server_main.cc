// sightlined: the Sightline scene-understanding server.
#include <malloc.h>

#include <csignal>

#include "server/server_options.h"
#include "server/sightlined.h"

namespace {

// Process-wide settings a server in someone else's process (a test) must
// not impose.
void ConfigureProcess() {
  // Recognition keeps its vote buffers per thread; what else a large call
  // allocates (results, messages) glibc would by default map and unmap every
  // time, and page faults here cost more than recognizing (bench/RESULTS.md).
  // Keep freed memory for reuse.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // With that, every malloc arena keeps its peak, and glibc gives each busy
  // thread its own (up to 8 per core): under a soak the resident memory
  // climbed for minutes, though nothing leaked (bench/RESULTS.md, "Soak").
  // Two arenas keep it flat at the same Recognize throughput.
  mallopt(M_ARENA_MAX, 2);
  // A client that hangs up while an HTTPS answer is written makes OpenSSL's
  // write() raise SIGPIPE, which would end the process; the write fails instead.
  std::signal(SIGPIPE, SIG_IGN);
}

}  // namespace

int main(int argc, char** argv) {
  sightline::server::ServerOptions options;
  if (auto exit_code = sightline::server::ParseServerOptions(argc, argv, options))
    return *exit_code;
  ConfigureProcess();
  // Signals are taken by this thread with sigwait, never in a handler; every
  // thread started later inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&signals, s);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  sightline::server::Logger log(options.log_format);
  sightline::server::Sightlined server(options, log);
  if (auto error = server.Start(); error != sightline::server::Sightlined::StartError::kNone)
    return static_cast<int>(error);
  // SIGHUP re-reads the TLS files; SIGTERM or SIGINT end the process.
  int signal = 0;
  while (sigwait(&signals, &signal) == 0 && signal == SIGHUP) server.ReloadTls();
  log.Info("shutdown.begin", {{"signal", signal == SIGTERM ? "SIGTERM" : "SIGINT"}});
  server.Shutdown(std::chrono::system_clock::now() + options.shutdown_grace);
  return 0;
}
