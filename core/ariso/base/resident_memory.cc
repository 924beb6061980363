#include "ariso/base/resident_memory.h"

#include <malloc.h>

#include <cstdio>
#include <cstring>

namespace ariso {
namespace {

// A "Key:   N kB" line of /proc/self/status, in bytes.
int64_t StatusBytes(const char* key) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  char line[256];
  int64_t bytes = -1;
  const size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f) != nullptr) {
    long long kib = 0;
    if (std::strncmp(line, key, n) == 0 && std::sscanf(line + n, " %lld", &kib) == 1) {
      bytes = static_cast<int64_t>(kib) * 1024;
      break;
    }
  }
  std::fclose(f);
  return bytes;
}

}  // namespace

int64_t ResidentBytes() { return StatusBytes("VmRSS:"); }
int64_t PeakResidentBytes() { return StatusBytes("VmHWM:"); }

bool ResetPeakResident() {
  FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (f == nullptr) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

void ReleaseFreeMemory() { malloc_trim(0); }

void ConfigureAllocator(int arenas) {
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kDirectBytes));
  mallopt(M_ARENA_MAX, arenas);
}

}  // namespace ariso
