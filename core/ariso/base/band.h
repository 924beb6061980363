// A monotonicity band [lo, hi] (docs/design.md §2.1, the paper's §4). Without a
// band, lo = hi = the isovalue. The partition built for a band serves every
// isovalue inside it.
#pragma once

#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace ariso {

struct Band {
  double lo = 0;
  double hi = 0;

  static Band Of(double isovalue) { return {isovalue, isovalue}; }
  bool single() const { return lo == hi; }
  bool Contains(double v) const { return lo <= v && v <= hi; }
  bool operator==(const Band&) const = default;
};

inline absl::Status CheckBand(const Band& band) {
  if (!std::isfinite(band.lo) || !std::isfinite(band.hi)) {
    return absl::InvalidArgumentError("the band ends must be finite numbers");
  }
  if (band.lo > band.hi) {
    return absl::InvalidArgumentError(absl::StrCat("the band [", band.lo, ", ", band.hi, "] is empty (lo > hi)"));
  }
  return absl::OkStatus();
}

// InvalidArgument unless `isovalue` lies inside the band.
inline absl::Status CheckIsovalueInBand(const Band& band, double isovalue) {
  if (band.Contains(isovalue)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("the isovalue ", isovalue, " lies outside the band [", band.lo, ", ", band.hi, "]"));
}

}  // namespace ariso
