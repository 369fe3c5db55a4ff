#pragma once

namespace sightline::server {

// What this process holds in memory now, for /metrics. The resident size
// keeps the high-water mark of the malloc arenas (the server keeps freed
// memory for reuse, server_main.cc), so it cannot tell a leak from a busy
// hour; the bytes malloc has handed out and not taken back can.
struct ProcessMemory {
  double resident_bytes = 0;       // VmRSS
  double heap_in_use_bytes = 0;    // allocated and not freed, all arenas and mmapped blocks
  double heap_reserved_bytes = 0;  // what the arenas and mmapped blocks hold from the system
};

ProcessMemory ReadProcessMemory();

}  // namespace sightline::server
