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
inline constexpr int64_t kDirectBytes = int64_t{1} << 20;
void ConfigureAllocator(int arenas);

}  // namespace ariso
