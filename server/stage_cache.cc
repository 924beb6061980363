#include "stage_cache.h"

#include <chrono>

#include "absl/strings/str_cat.h"

namespace ariso::server {

std::string_view CacheName(CacheKind kind) {
  switch (kind) {
    case CacheKind::kFlags: return "flags";
    case CacheKind::kPartition: return "partition";
    case CacheKind::kMesh: return "mesh";
    case CacheKind::kTets: return "tetrahedra";
  }
  return "?";
}

namespace {

bool OwnFailure(const absl::Status& s) { return absl::IsCancelled(s) || absl::IsDeadlineExceeded(s); }

std::string MiB(size_t bytes) { return absl::StrCat(static_cast<double>(bytes) / (1 << 20)); }

}  // namespace

absl::Status StageCache::TooLarge(CacheKind kind, size_t bytes) const {
  return absl::ResourceExhaustedError(absl::StrCat("the ", std::string(CacheName(kind)), " of this request takes ",
                                                   MiB(bytes), " MiB, more than the whole cache budget (", MiB(budget_),
                                                   " MiB, --cache-mb); retrying will not help"));
}

std::string StageCache::FullKey(CacheKind kind, const std::string& key) {
  return absl::StrCat(std::string(1, static_cast<char>('0' + static_cast<int>(kind))), key);
}

bool StageCache::WaitFor(const Flight& f, std::unique_lock<std::mutex>& lock, const Monitor* monitor) const {
  while (!f.done) {
    flight_done_.wait_for(lock, std::chrono::milliseconds(20));
    if (f.done || monitor == nullptr) continue;
    lock.unlock();  // asking the call may take a while: not under the cache's lock
    const bool cancelled = monitor->Cancelled();
    lock.lock();
    if (cancelled && !f.done) return false;
  }
  return true;
}

std::shared_ptr<const void> StageCache::PeekErased(CacheKind kind, const std::string& key,
                                                   const Monitor* monitor) const {
  const std::string full_key = FullKey(kind, key);
  std::unique_lock lock(mutex_);
  if (auto it = entries_.find(full_key); it != entries_.end()) return it->second.value.data;
  auto flight = flights_.find(full_key);
  if (flight == flights_.end()) return nullptr;
  const std::shared_ptr<Flight> f = flight->second;
  if (!WaitFor(*f, lock, monitor)) return nullptr;
  return f->status.ok() ? f->data : nullptr;
}

absl::StatusOr<std::pair<std::shared_ptr<const void>, bool>> StageCache::GetOrComputeErased(
    CacheKind kind, const std::string& key, const Monitor* monitor,
    absl::FunctionRef<absl::StatusOr<Value>()> compute) {
  const std::string full_key = FullKey(kind, key);
  CacheCounters& counters = counters_[static_cast<int>(kind)];
  std::unique_lock lock(mutex_);
  while (true) {
    if (auto it = entries_.find(full_key); it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.lru);
      ++counters.hits;
      return std::pair{it->second.value.data, true};
    }
    auto flight = flights_.find(full_key);
    if (flight == flights_.end()) break;
    // Another request computes it: wait, watching our own cancellation.
    const std::shared_ptr<Flight> f = flight->second;
    if (!WaitFor(*f, lock, monitor)) return absl::CancelledError("request cancelled");
    if (f->status.ok()) {
      ++counters.hits;
      return std::pair{f->data, true};
    }
    if (!OwnFailure(f->status)) return f->status;
    // Its request gave up: try again (we may compute it ourselves).
  }
  ++counters.misses;
  if (auto it = too_large_.find(full_key); it != too_large_.end()) return TooLarge(kind, it->second);
  auto flight = std::make_shared<Flight>();
  flights_.emplace(full_key, flight);
  lock.unlock();

  absl::StatusOr<Value> value = absl::InternalError("not computed");
  try {
    value = compute();
  } catch (const std::bad_alloc&) {
    value = absl::ResourceExhaustedError(absl::StrCat("out of memory computing the ", std::string(CacheName(kind))));
  } catch (const std::exception& e) {
    value = absl::InternalError(absl::StrCat("computing the ", std::string(CacheName(kind)), ": ", e.what()));
  }
  const size_t too_large = value.ok() && value->bytes > budget_ ? value->bytes : 0;
  if (too_large > 0) value = TooLarge(kind, too_large);

  lock.lock();
  flights_.erase(full_key);
  flight->done = true;
  if (too_large > 0 && too_large_.size() < kTooLargeKept) too_large_.emplace(full_key, too_large);
  if (!value.ok()) {
    flight->status = value.status();
    flight_done_.notify_all();
    return value.status();
  }
  flight->data = value->data;
  lru_.push_front(full_key);
  entries_.emplace(full_key, Entry{kind, *value, lru_.begin()});
  used_ += value->bytes;
  ++counters.computed;
  ++counters.entries;
  counters.bytes += value->bytes;
  EvictToFit();
  flight_done_.notify_all();
  return std::pair{value->data, false};
}

void StageCache::EvictToFit() {
  // The newest entry (front) fits on its own; evict from the back.
  while (used_ > budget_ && lru_.size() > 1) {
    auto it = entries_.find(lru_.back());
    CacheCounters& c = counters_[static_cast<int>(it->second.kind)];
    ++c.evictions;
    --c.entries;
    c.bytes -= it->second.value.bytes;
    used_ -= it->second.value.bytes;
    entries_.erase(it);
    lru_.pop_back();
  }
}

std::array<CacheCounters, kCacheKinds> StageCache::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

size_t StageCache::used_bytes() const {
  std::lock_guard lock(mutex_);
  return used_;
}

}  // namespace ariso::server
