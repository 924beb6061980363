// Small helpers the benchmark programs share: timing and failing loudly.
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace bench {

using Clock = std::chrono::steady_clock;

inline double Since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Prints "what: message" and exits 1.
[[noreturn]] inline void Fail(const std::string& what, const absl::Status& status) {
  std::fprintf(stderr, "%s: %s\n", what.c_str(), std::string(status.message()).c_str());
  std::exit(1);
}

// The value, or Fail.
template <class T>
T Ok(absl::StatusOr<T> r, const std::string& what) {
  if (!r.ok()) Fail(what, r.status());
  return *std::move(r);
}

}  // namespace bench
