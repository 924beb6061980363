// Band flags (docs/design.md §2.1): what the monotonicity tests of a band read.
//
// For the band's two thresholds the sign labels of every vertex (after the
// cleanup overlay), bit-packed as in sign_labels.h. An edge (v, v + e_a) is
// *up* for a threshold when labelled (-, +), *down* when (+, -); the flags of
// a box face are the OR of its grid edges' up/down bits, four bits per axis:
//
//   bit 4a + 0: some a-edge is up for lo     bit 4a + 2: ... up for hi
//   bit 4a + 1: some a-edge is down for lo   bit 4a + 3: ... down for hi
//
// The face is monotonic along a w.r.t. the band when it has no down bit or
// no up bit along a (for both thresholds at once). The flags of a box are
// the OR of its parts' flags, so the partition merges them bottom-up per
// dyadic block (monotonicity.h) instead of storing them per cube.
//
// Cost: 1 bit per vertex without a band, 2 with one (plus row padding), plus
// the overlay. A key of the server's cache: (volume, band, cleanup size).
//
//   ARISO_ASSIGN_OR_RETURN(ValueOverlay overlay, RemoveSmallComponents(grid, band, 100));
//   const BandFlags<3> flags = ComputeBandFlags(grid, band, std::move(overlay));
#pragma once

#include <cstdint>
#include <optional>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/sign_labels.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

using FaceFlags = uint32_t;

// Monotonic along `axis` w.r.t. the band, given face flags.
inline bool Monotonic(FaceFlags flags, int axis) {
  const uint32_t f = flags >> (4 * axis) & 0xF;
  return (f & 0b1010) == 0 || (f & 0b0101) == 0;
}

template <int D>
struct BandFlags {
  Band band;
  int64_t min_component = 0;  // cleanup size the overlay was made with
  ValueOverlay overlay;
  SignLabels<D> lo;                 // value > band.lo
  std::optional<SignLabels<D>> hi;  // value > band.hi; absent when lo == hi

  const SignLabels<D>& labels_hi() const { return hi ? *hi : lo; }
  size_t memory_bytes() const { return lo.memory_bytes() + (hi ? hi->memory_bytes() : 0) + overlay.memory_bytes(); }
};

// The labels of `grid` through `overlay` for both thresholds of `band`.
// Parallel (TBB); independent of the thread count. Cancelled when the
// monitor asks.
template <int D>
absl::StatusOr<BandFlags<D>> ComputeBandFlags(const Grid<D>& grid, const Band& band, int64_t min_component,
                                              ValueOverlay overlay, const Monitor* monitor = nullptr);

}  // namespace ariso
