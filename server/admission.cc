#include "admission.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace ariso::server {

WorkTicket::~WorkTicket() {
  if (owner_ != nullptr) owner_->Release(bytes_);
}

bool WorkAdmission::Fits(size_t bytes) const {
  return counters_.running < options_.slots && counters_.admitted_bytes + bytes <= options_.budget_bytes;
}

absl::StatusOr<WorkTicket> WorkAdmission::Admit(size_t bytes, const Monitor* monitor, const std::string& advice) {
  std::unique_lock lock(mutex_);
  if (bytes > options_.budget_bytes) {
    ++counters_.refused;
    return absl::ResourceExhaustedError(absl::StrCat(
        "this computation needs about ", (bytes + (1 << 20) - 1) >> 20,
        " MiB of working memory, more than the server's whole work budget of ", options_.budget_bytes >> 20,
        " MiB (--work-mb): retrying will not help", advice.empty() ? "" : "; ", advice));
  }
  // First come, first served: the head of the queue goes when it fits.
  const uint64_t ticket = next_ticket_++;
  if (!waiting_.empty() || !Fits(bytes)) {
    if (static_cast<int>(waiting_.size()) >= options_.queue) {
      ++counters_.refused;
      return absl::ResourceExhaustedError(absl::StrCat("server busy: ", counters_.running, " computations running and ",
                                                       waiting_.size(), " waiting (--max-inflight ", options_.slots,
                                                       ", --queue ", options_.queue, "); retry in a few seconds"));
    }
    waiting_.push_back(ticket);
    ++counters_.waited;
    while (waiting_.front() != ticket || !Fits(bytes)) {
      if (monitor != nullptr) {
        lock.unlock();  // a client's monitor may write to the network
        monitor->Progress("queued", 0.0);
        lock.lock();
        if (waiting_.front() == ticket && Fits(bytes)) break;
      }
      if (IsCancelled(monitor)) {
        waiting_.erase(std::find(waiting_.begin(), waiting_.end(), ticket));
        changed_.notify_all();
        return absl::CancelledError("cancelled while waiting for room to compute");
      }
      changed_.wait_for(lock, std::chrono::milliseconds(20));
    }
    waiting_.pop_front();
    changed_.notify_all();  // the next one may fit too
  }
  ++counters_.running;
  counters_.admitted_bytes += bytes;
  ++counters_.admitted;
  return WorkTicket(this, bytes);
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
