#include "admission.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"

namespace ariso::server {

WorkTicket::~WorkTicket() {
  if (owner_ != nullptr) owner_->Release(bytes_);
}

bool WorkAdmission::Fits(size_t bytes) const {
  return counters_.running < options_.slots && counters_.admitted_bytes + bytes <= options_.budget_bytes;
}

absl::Status WorkAdmission::WaitInQueue(std::unique_lock<std::mutex>& lock, uint64_t ticket, const Monitor* monitor,
                                        absl::FunctionRef<bool()> ready) {
  // Tickets ahead, at most: those cancelled in between have left.
  const uint64_t first_ahead = ticket - waiting_.front();
  uint64_t told = first_ahead + 1;
  while (!ready()) {
    const uint64_t ahead = ticket - waiting_.front();
    if (monitor != nullptr && ahead != told) {
      told = ahead;
      lock.unlock();  // a client's monitor may write to the network
      monitor->Progress("queued", first_ahead == 0
                                      ? 0.0
                                      : static_cast<double>(first_ahead - ahead) / static_cast<double>(first_ahead));
      lock.lock();
      continue;
    }
    if (IsCancelled(monitor)) {
      waiting_.erase(std::find(waiting_.begin(), waiting_.end(), ticket));
      changed_.notify_all();
      return absl::CancelledError("cancelled while waiting for room to compute");
    }
    changed_.wait_for(lock, std::chrono::milliseconds(20));
  }
  return absl::OkStatus();
}

absl::StatusOr<WorkTicket> WorkAdmission::Admit(absl::FunctionRef<absl::StatusOr<WorkNeed>()> estimate,
                                                const Monitor* monitor) {
  std::unique_lock lock(mutex_);
  // First come, first served: the head of the queue is estimated, then
  // goes when it fits.
  if (!waiting_.empty() && static_cast<int>(waiting_.size()) >= options_.queue) {
    ++counters_.refused;
    return Busy();
  }
  const uint64_t ticket = next_ticket_++;
  waiting_.push_back(ticket);
  bool waited = waiting_.size() > 1;
  // Leaves the queue, letting the next one be the head.
  const auto leave = [&] {
    waiting_.pop_front();
    changed_.notify_all();
  };
  ARISO_RETURN_IF_ERROR(WaitInQueue(lock, ticket, monitor, [&] { return waiting_.front() == ticket; }));
  lock.unlock();
  absl::StatusOr<WorkNeed> need = estimate();
  lock.lock();
  if (!need.ok()) {
    leave();
    return need.status();
  }
  const size_t bytes = need->bytes;
  if (bytes > options_.budget_bytes) {
    leave();
    ++counters_.refused;
    return absl::ResourceExhaustedError(absl::StrCat(
        "this computation needs about ", (bytes + (1 << 20) - 1) >> 20,
        " MiB of working memory, more than the server's whole work budget of ", options_.budget_bytes >> 20,
        " MiB (--work-mb): retrying will not help", need->advice.empty() ? "" : "; ", need->advice));
  }
  if (!Fits(bytes)) {
    if (options_.queue == 0) {
      leave();
      ++counters_.refused;
      return Busy();
    }
    waited = true;
    ARISO_RETURN_IF_ERROR(WaitInQueue(lock, ticket, monitor, [&] { return Fits(bytes); }));
  }
  leave();  // the next one may fit too
  ++counters_.running;
  counters_.admitted_bytes += bytes;
  ++counters_.admitted;
  counters_.waited += waited;
  return WorkTicket(this, bytes);
}

absl::Status WorkAdmission::Busy() const {
  return absl::ResourceExhaustedError(absl::StrCat("server busy: ", counters_.running, " computations running and ",
                                                   waiting_.size(), " waiting (--max-inflight ", options_.slots,
                                                   ", --queue ", options_.queue, "); retry in a few seconds"));
}

void WorkAdmission::Release(size_t bytes) {
  std::lock_guard lock(mutex_);
  --counters_.running;
  counters_.admitted_bytes -= bytes;
  changed_.notify_all();
}

AdmissionCounters WorkAdmission::counters() const {
  std::lock_guard lock(mutex_);
  AdmissionCounters c = counters_;
  c.queued = static_cast<int>(waiting_.size());
  return c;
}

}  // namespace ariso::server
