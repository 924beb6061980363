// The process's resident memory, from /proc (Linux): what a working-memory
// estimate (product/work_estimate.h) is measured against.
//
//   ReleaseFreeMemory();                 // freed pages back to the system first
//   const int64_t before = ResidentBytes();
//   ResetPeakResident();                 // VmHWM := VmRSS
//   ... compute ...
//   const int64_t work = PeakResidentBytes() - before;
//
// `pid` 0 is this process; another's needs the rights to read (and, to
// reset, write) its /proc entries. Each returns -1 (or false) where /proc
// does not tell.
#pragma once

#include <cstdint>

namespace ariso {

int64_t ResidentBytes(int pid = 0);      // VmRSS
int64_t PeakResidentBytes(int pid = 0);  // VmHWM: the highest VmRSS since start or the last reset
bool ResetPeakResident(int pid = 0);     // writes 5 to /proc/PID/clear_refs
// Hands the pages of freed allocations back to the system (malloc_trim).
void ReleaseFreeMemory();

// The allocator the estimates of product/work_estimate.h are measured
// with (call once, first thing in main): allocations of kDirectBytes or more
// are mapped from the system and unmapped when freed, so resident memory
// follows what is live instead of what glibc's arenas kept (its default
// threshold grows up to 32 MiB, and then a freed temporary stays resident
// until it is reused or trimmed: the same computation peaked up to 30 %
// higher or lower by what ran before it); and at most `arenas` malloc
// arenas, so that memory one computation's threads freed serves the next.
//
// And, where the kernel backs memory with transparent huge pages only on
// request (/sys/kernel/mm/transparent_hugepage/enabled is "madvise", as on
// Debian), it asks for them on those blocks: it executes the program again
// (`argv`, same pid) with glibc's tunable glibc.malloc.hugetlb=1 in
// GLIBC_TUNABLES, which glibc reads only at start. A 2 MiB page is one page
// fault where 4 KiB pages are 512; the conforming steps allocate and fill
// hundreds of MiB in blocks that live for one round, and on a virtual
// machine, where a fault costs microseconds, 4 KiB faults were a third of a
// cold adaptive run (docs/service.md). Resident memory grows by less than
// 2 MiB per live block (3-7 % on the peaks measured). ARISO_HUGE_PAGES=0 in
// the environment turns this off.
// Returns only if it did not execute again.
inline constexpr int64_t kDirectBytes = int64_t{1} << 20;
void ConfigureAllocator(int arenas, char** argv);

}  // namespace ariso
