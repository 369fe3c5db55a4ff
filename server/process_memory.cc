#include "server/process_memory.h"

#include <malloc.h>
#include <unistd.h>

#include <fstream>

namespace sightline::server {

ProcessMemory ReadProcessMemory() {
  ProcessMemory memory;
  // statm: sizes in pages; the second is the resident set.
  std::ifstream statm("/proc/self/statm");
  long size_pages = 0;
  long resident_pages = 0;
  if (statm >> size_pages >> resident_pages)
    memory.resident_bytes = double(resident_pages) * double(sysconf(_SC_PAGESIZE));
  const struct mallinfo2 heap = mallinfo2();
  memory.heap_in_use_bytes = double(heap.uordblks + heap.hblkhd);
  memory.heap_reserved_bytes = double(heap.arena + heap.hblkhd);
  return memory;
}

}  // namespace sightline::server
