#include "ariso/base/resident_memory.h"

#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace ariso {
namespace {

// /proc/PID/NAME, or /proc/self/NAME for pid 0.
std::string ProcPath(int pid, const char* name) {
  return (pid == 0 ? std::string("/proc/self/") : "/proc/" + std::to_string(pid) + "/") + name;
}

// A "Key:   N kB" line of /proc/PID/status, in bytes.
int64_t StatusBytes(int pid, const char* key) {
  FILE* f = std::fopen(ProcPath(pid, "status").c_str(), "r");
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

int64_t ResidentBytes(int pid) { return StatusBytes(pid, "VmRSS:"); }
int64_t PeakResidentBytes(int pid) { return StatusBytes(pid, "VmHWM:"); }

bool ResetPeakResident(int pid) {
  FILE* f = std::fopen(ProcPath(pid, "clear_refs").c_str(), "w");
  if (f == nullptr) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

void ReleaseFreeMemory() { malloc_trim(0); }

namespace {

// Whether the kernel gives transparent huge pages only where madvise asks.
bool HugePagesOnRequest() {
  FILE* f = std::fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
  if (f == nullptr) return false;
  char line[128] = {};
  const bool read = std::fgets(line, sizeof line, f) != nullptr;
  std::fclose(f);
  return read && std::strstr(line, "[madvise]") != nullptr;
}

void AskForHugePages(char** argv) {
  constexpr const char* kTunable = "glibc.malloc.hugetlb";
  const char* off = std::getenv("ARISO_HUGE_PAGES");
  if ((off != nullptr && std::strcmp(off, "0") == 0) || !HugePagesOnRequest()) return;
  const char* env = std::getenv("GLIBC_TUNABLES");
  if (env != nullptr && std::strstr(env, kTunable) != nullptr) return;  // set: by us, or by the user
  const bool had = env != nullptr;
  const std::string tunables = had ? env : "";  // setenv may free env's string
  std::string value = tunables.empty() ? std::string() : tunables + ":";
  value += std::string(kTunable) + "=1";
  // The program's own path (readlink, not "/proc/self/exe" itself: under
  // valgrind that names valgrind's tool, its readlink the program).
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return;
  self[n] = '\0';
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0) return;
  execv(self, argv);
  // execv failed: go on with 4 KiB pages.
  if (had) {
    setenv("GLIBC_TUNABLES", tunables.c_str(), 1);
  } else {
    unsetenv("GLIBC_TUNABLES");
  }
}

}  // namespace

void ConfigureAllocator(int arenas, char** argv) {
  AskForHugePages(argv);
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kDirectBytes));
  mallopt(M_ARENA_MAX, arenas);
}

}  // namespace ariso
