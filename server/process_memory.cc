#include "server/process_memory.h"

#include <malloc.h>
#include <unistd.h>

#include <fstream>

namespace sightline::server {

double ResidentBytes() {
  // statm: sizes in pages; the second is the resident set.
  std::ifstream statm("/proc/self/statm");
  long size_pages = 0;
  long resident_pages = 0;
  if (!(statm >> size_pages >> resident_pages)) return 0;
  return double(resident_pages) * double(sysconf(_SC_PAGESIZE));
}

HeapBytes ReadHeapBytes() {
  const struct mallinfo2 heap = mallinfo2();
  return {double(heap.uordblks + heap.hblkhd), double(heap.arena + heap.hblkhd)};
}

}  // namespace sightline::server
