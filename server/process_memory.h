#pragma once

namespace sightline::server {

// What this process holds in memory now, for /metrics. The resident size
// keeps the high-water mark of the malloc arenas (the server keeps freed
// memory for reuse, server_main.cc), so it cannot tell a leak from a busy
// hour; the bytes malloc has handed out and not taken back can.

// VmRSS; 0 if /proc is unreadable.
double ResidentBytes();

struct HeapBytes {
  double in_use = 0;    // allocated and not freed, all arenas and mmapped blocks
  double reserved = 0;  // what the arenas and mmapped blocks hold from the system
};
HeapBytes ReadHeapBytes();

}  // namespace sightline::server
