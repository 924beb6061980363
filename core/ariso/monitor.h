// Progress reporting and cancellation for long computations.
//
// Long steps (reading, extraction, ...) take an optional `const Monitor*`.
// They call Progress() now and then (from any thread; implementations must be
// thread-safe) and poll Cancelled() between stages and inside long loops; when
// it returns true they stop and return absl::CancelledError.
//
//   TerminalProgress progress;            // prints to stderr if it is a tty
//   auto mesh = ExtractFull(grid, iso, options, &progress);
#pragma once

#include <string_view>

namespace ariso {

class Monitor {
 public:
  virtual ~Monitor() = default;
  // `fraction` in [0, 1] of the named stage.
  virtual void Progress(std::string_view /*stage*/, double /*fraction*/) const {}
  virtual bool Cancelled() const { return false; }
};

}  // namespace ariso
