#pragma once
// The peak resident memory of a process the tests started, and starting it
// over, to measure what one piece of work costs it (Linux /proc).

#include <gtest/gtest.h>
#include <sys/types.h>

#include <fstream>
#include <string>

namespace sightline::integration {

// The process's peak resident memory (VmHWM) in MiB.
inline double PeakRssMib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  ADD_FAILURE() << "no VmHWM in /proc/" << pid << "/status";
  return 0;
}

// Starts the peak over at the current RSS (clear_refs 5).
inline void ResetPeakRss(pid_t pid) {
  std::ofstream("/proc/" + std::to_string(pid) + "/clear_refs") << "5";
}

}  // namespace sightline::integration
