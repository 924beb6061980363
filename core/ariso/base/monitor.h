// Progress reporting, cancellation and stage timing for long computations.
//
// Long steps (reading, extraction, ...) take an optional `const Monitor*`.
// They call Progress() now and then (from any thread; implementations must be
// thread-safe) and poll Cancelled() between stages and inside long loops; when
// it returns true they stop and return absl::CancelledError (CheckCancelled):
// every step that takes a monitor returns absl::Status or absl::StatusOr,
// never an incomplete result. Once Cancelled() has returned true it must
// keep doing so.
//
//   TerminalProgress progress;            // prints to stderr if it is a tty
//   auto mesh = ExtractFull(grid, iso, options, &progress);
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"

namespace ariso {

class Monitor {
 public:
  virtual ~Monitor() = default;
  // `fraction` in [0, 1] of the named stage.
  virtual void Progress(std::string_view /*stage*/, double /*fraction*/) const {}
  virtual bool Cancelled() const { return false; }
};

// True when `monitor` is set and asks to stop.
inline bool IsCancelled(const Monitor* monitor) { return monitor != nullptr && monitor->Cancelled(); }
// Cancelled ("STEP cancelled") when `monitor` asks to stop, else OK.
inline absl::Status CheckCancelled(const Monitor* monitor, std::string_view step) {
  if (!IsCancelled(monitor)) return absl::OkStatus();
  return absl::CancelledError(std::string(step) + " cancelled");
}

// The stages whose seconds a product's stats report: one vocabulary from the
// pipeline to the stats JSON and the proto (StageTime.stage, by name).
enum class Stage : uint8_t {
  kLoad,
  kCleanup,
  kFlags,
  kPartition,
  kConform,
  kEdges,
  kExtract,
  kLift,
  kSliceIndex,
  kSlice,
  kBoundary,
  kAnalyze,
  kEncode,
  kWrite,
  kWriteBoundary,
  kSliceAnalyze,
  kError,
  kTotal,
};
inline constexpr std::array<std::string_view, static_cast<size_t>(Stage::kTotal) + 1> kStageNames = {
    "load",  "cleanup",  "flags",   "partition", "conform", "edges",          "extract",       "lift",  "slice_index",
    "slice", "boundary", "analyze", "encode",    "write",   "write_boundary", "slice_analyze", "error", "total"};
static_assert(std::ranges::none_of(kStageNames, &std::string_view::empty), "a Stage without a name");
constexpr std::string_view StageName(Stage stage) { return kStageNames[static_cast<size_t>(stage)]; }
// The stage a name names; nullopt for one this build does not know (a
// newer server's).
inline std::optional<Stage> StageOf(std::string_view name) {
  for (size_t k = 0; k < kStageNames.size(); ++k) {
    if (kStageNames[k] == name) return static_cast<Stage>(k);
  }
  return std::nullopt;
}

// Wall-clock seconds per stage, in pipeline order, and the clock that
// measures them (Lap: seconds since the last lap, or since construction).
using StageSeconds = std::vector<std::pair<Stage, double>>;

class Stopwatch {
 public:
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Counts work done by parallel tasks and forwards it to a Monitor about a
// hundred times per stage. Thread-safe; a null monitor makes it a no-op.
class StageProgress {
 public:
  StageProgress(const Monitor* monitor, std::string stage, int64_t total)
      : monitor_(monitor), stage_(std::move(stage)), total_(total > 0 ? total : 1) {}

  void Add(int64_t done) {
    if (monitor_ == nullptr) return;
    const int64_t now = done_.fetch_add(done, std::memory_order_relaxed) + done;
    const int64_t percent = now * 100 / total_;
    int64_t last = reported_.load(std::memory_order_relaxed);
    while (percent > last) {
      if (reported_.compare_exchange_weak(last, percent)) {
        monitor_->Progress(stage_, static_cast<double>(now) / static_cast<double>(total_));
        break;
      }
    }
  }
  // True once the monitor asks to stop.
  bool Cancelled() const { return monitor_ != nullptr && monitor_->Cancelled(); }

 private:
  const Monitor* monitor_;
  std::string stage_;
  int64_t total_;
  std::atomic<int64_t> done_{0};
  std::atomic<int64_t> reported_{-1};
};

}  // namespace ariso
