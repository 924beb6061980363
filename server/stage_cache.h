// The server's caches (docs/design.md §3): band flags, partitions and encoded
// meshes, plus 4D isosurfaces (tetrahedra) to slice, under one memory budget.
//
// Each entry is an immutable value held by shared_ptr, under a string key
// and one of four kinds. Entries are evicted least recently used first,
// across kinds, until the bytes of all entries fit the budget; a request
// still using an evicted value keeps it alive until it is done (so memory can
// briefly exceed the budget by what requests in flight hold).
//
// Single flight: when several requests ask for the same missing entry, one
// computes it and the others wait for its result (they count as hits). A
// failed computation is not kept; when it failed because its own request was
// cancelled or ran out of time, a waiting request computes it again itself.
// A waiter whose own monitor cancels stops waiting (Cancelled).
//
// A value larger than the whole budget is refused with ResourceExhausted
// (nothing is kept), and its key is remembered so that asking again is
// refused at once instead of recomputed. A computation that throws
// (std::bad_alloc: ResourceExhausted, others: Internal) fails like one that
// returns an error. Thread-safe.
//
// Cost: per entry its value's memory_bytes() (counted) plus ~200 bytes of
// bookkeeping (not counted).
//
//   StageCache cache(512 << 20);
//   ARISO_ASSIGN_OR_RETURN(auto found, cache.GetOrCompute<BandFlags<3>>(
//       flags_key, monitor, [&] { return PrepareBand(grid, band, 0, &seconds); }));
//   // found.value: shared_ptr<const BandFlags<3>>; found.hit
#pragma once

#include <array>
#include <concepts>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "ariso/base/monitor.h"

namespace ariso::server {

enum class CacheKind { kFlags = 0, kPartition = 1, kMesh = 2, kTets = 3 };
inline constexpr int kCacheKinds = 4;
std::string_view CacheName(CacheKind kind);  // "flags", "partition", "mesh", "tetrahedra"

// Which cache a key type files its values in, and which values it may file:
// each key type of the caches (cache_keys.h) specializes it, so that a value
// goes only under its own stage's key and a key only into its own kind.
//   template <> struct CacheEntry<FlagsKey> {
//     static constexpr CacheKind kind = CacheKind::kFlags;
//     template <class T> static constexpr bool holds = IsBandFlags<T>;
//   };
template <class Key>
struct CacheEntry;
template <class Key, class T>
concept CacheKeyOf = CacheEntry<Key>::template holds<T>&& requires(const Key& key) {
  { key.Encode() } -> std::convertible_to<std::string>;
};

struct CacheCounters {
  uint64_t hits = 0;
  uint64_t misses = 0;
  uint64_t computed = 0;  // successful computations (kept entries)
  uint64_t evictions = 0;
  uint64_t entries = 0;  // now
  uint64_t bytes = 0;    // now
};

class StageCache {
 public:
  explicit StageCache(size_t budget_bytes) : budget_(budget_bytes) {}

  template <class T>
  struct Found {
    std::shared_ptr<const T> value;
    bool hit = false;
  };

  // The value under `key`, computing it with `compute` (returning
  // absl::StatusOr<T>, T with memory_bytes()) when missing.
  template <class T, class Key, class Compute>
  requires CacheKeyOf<Key, T> absl::StatusOr<Found<T>> GetOrCompute(const Key& key, const Monitor* monitor,
                                                                    Compute&& compute) {
    auto found = GetOrComputeErased(CacheEntry<Key>::kind, key.Encode(), monitor, [&]() -> absl::StatusOr<Value> {
      absl::StatusOr<T> v = compute();
      if (!v.ok()) return v.status();
      const size_t bytes = v->memory_bytes();
      return Value{std::make_shared<const T>(std::move(*v)), bytes};
    });
    if (!found.ok()) return found.status();
    return Found<T>{std::static_pointer_cast<const T>(found->first), found->second};
  }

  // The value under `key` if it is held, or once the computation of it that
  // runs now ends well; nullptr otherwise (also when `monitor` cancels while
  // it waits). For estimates: it may be evicted the moment after. Counts
  // nothing.
  template <class T, class Key>
  requires CacheKeyOf<Key, T> std::shared_ptr<const T> Peek(const Key& key, const Monitor* monitor)
  const { return std::static_pointer_cast<const T>(PeekErased(CacheEntry<Key>::kind, key.Encode(), monitor)); }

  std::array<CacheCounters, kCacheKinds> counters() const;
  size_t used_bytes() const;
  size_t budget_bytes() const { return budget_; }

 private:
  struct Value {
    std::shared_ptr<const void> data;
    size_t bytes = 0;
  };
  struct Entry {
    CacheKind kind;
    Value value;
    std::list<std::string>::iterator lru;
  };
  struct Flight {
    bool done = false;
    absl::Status status;
    std::shared_ptr<const void> data;
  };

  absl::StatusOr<std::pair<std::shared_ptr<const void>, bool>> GetOrComputeErased(
      CacheKind kind, const std::string& key, const Monitor* monitor,
      absl::FunctionRef<absl::StatusOr<Value>()> compute);
  std::shared_ptr<const void> PeekErased(CacheKind kind, const std::string& key, const Monitor* monitor) const;
  // Waits, under `lock` on mutex_, until `f` is done (true) or `monitor`
  // cancels first (false).
  bool WaitFor(const Flight& f, std::unique_lock<std::mutex>& lock, const Monitor* monitor) const;
  void EvictToFit();  // mutex_ held
  absl::Status TooLarge(CacheKind kind, size_t bytes) const;
  static std::string FullKey(CacheKind kind, const std::string& key);
  static constexpr size_t kTooLargeKept = 4096;

  const size_t budget_;
  mutable std::mutex mutex_;
  mutable std::condition_variable flight_done_;
  std::unordered_map<std::string, Entry> entries_;  // key: kind byte + key
  std::list<std::string> lru_;                      // most recent first
  std::unordered_map<std::string, std::shared_ptr<Flight>> flights_;
  std::unordered_map<std::string, size_t> too_large_;  // refused keys and their sizes
  std::array<CacheCounters, kCacheKinds> counters_{};
  size_t used_ = 0;
};

}  // namespace ariso::server
