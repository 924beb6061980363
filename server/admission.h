// Admission of work, not calls: a request computes something (a mesh, a
// partition) only after WorkAdmission::Admit lets it, while requests that
// the caches answer or that join a computation already running (single
// flight, stage_cache.h) pass without asking. Admit holds a computation
// back while `slots` others run or while its estimated transient memory
// would take the admitted estimates above the work budget; it then waits in
// a FIFO queue of at most `queue` computations, until there is room, its
// call's deadline passes or the client goes away (the monitor). Refused:
// a full queue, and an estimate larger than the whole budget (it would
// never fit: the message says by how much), both ResourceExhausted with
// what to change. Thread-safe.
//
// The estimate is the computation's working memory on top of the volume
// and the caches (ariso/product/work_estimate.h). It is made when the
// computation reaches the head of the queue, one at a time: estimating
// reads the samples, and a thousand calls arriving at once must not read
// them a thousand times at once. While a computation waits its monitor
// hears the stage "queued", once on arrival and whenever it moves up
// (fraction: the share of the queue ahead of it on arrival that has gone).
//
//   WorkAdmission admission({.slots = 4, .budget_bytes = size_t{4} << 30, .queue = 64});
//   ARISO_ASSIGN_OR_RETURN(WorkTicket ticket, admission.Admit([&] { return NeedOf(...); }, &monitor));
//   ... compute; the ticket's destructor frees its slot and bytes
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "ariso/base/monitor.h"

namespace ariso::server {

struct AdmissionOptions {
  int slots = 4;                          // computations at once (--max-inflight)
  size_t budget_bytes = size_t{4} << 30;  // sum of admitted estimates (--work-mb)
  int queue = 64;                         // computations waiting at most (--queue)
};

struct AdmissionCounters {
  int running = 0;
  int queued = 0;
  size_t admitted_bytes = 0;
  uint64_t admitted = 0;  // computations let through, ever
  uint64_t waited = 0;    // of those, how many waited in the queue
  uint64_t refused = 0;   // queue full or larger than the budget
};

// What a computation needs: its estimate, and what would fit instead (the
// end of its refusal when it exceeds the whole budget).
struct WorkNeed {
  size_t bytes = 0;
  std::string advice;
};

class WorkAdmission;

// A running computation's place; moves, frees it once.
class WorkTicket {
 public:
  WorkTicket(WorkTicket&& other) noexcept : owner_(other.owner_), bytes_(other.bytes_) { other.owner_ = nullptr; }
  WorkTicket& operator=(WorkTicket&&) = delete;
  ~WorkTicket();

 private:
  friend class WorkAdmission;
  WorkTicket(WorkAdmission* owner, size_t bytes) : owner_(owner), bytes_(bytes) {}
  WorkAdmission* owner_;
  size_t bytes_;
};

class WorkAdmission {
 public:
  explicit WorkAdmission(const AdmissionOptions& options) : options_(options) {}

  // Waits for its turn, calls `estimate` (its errors are returned), then
  // waits for room for what it needs. ResourceExhausted: the queue is
  // full, or the need exceeds the budget (the message ends with its
  // advice); Cancelled: the monitor stopped the call while it waited.
  absl::StatusOr<WorkTicket> Admit(absl::FunctionRef<absl::StatusOr<WorkNeed>()> estimate, const Monitor* monitor);
  // A need known in advance.
  absl::StatusOr<WorkTicket> Admit(size_t bytes, const Monitor* monitor) {
    return Admit([bytes]() -> absl::StatusOr<WorkNeed> { return WorkNeed{.bytes = bytes, .advice = {}}; }, monitor);
  }

  AdmissionCounters counters() const;
  const AdmissionOptions& options() const { return options_; }

 private:
  friend class WorkTicket;
  void Release(size_t bytes);
  bool Fits(size_t bytes) const;  // under mutex_
  absl::Status Busy() const;      // under mutex_: the refusal of a full queue
  // Waits under `lock` until `ready()`, telling `monitor` its place in the
  // queue; Cancelled (and out of the queue) when the monitor stops the call.
  absl::Status WaitInQueue(std::unique_lock<std::mutex>& lock, uint64_t ticket, const Monitor* monitor,
                           absl::FunctionRef<bool()> ready);

  const AdmissionOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<uint64_t> waiting_;  // tickets in arrival order
  uint64_t next_ticket_ = 0;
  AdmissionCounters counters_;
};

}  // namespace ariso::server
