// Topological cleanup (docs/design.md §2.5, the paper's first step): small
// connected components of `+` and of `-` vertices change sign.
//
// For a band [lo, hi] (lo = hi = the isovalue without a band):
//   1. components of vertices with value > lo, joined across every cube
//      (3^D - 1 neighbours: the convex-hull table joins all `+` corners of a
//      cube), with fewer than `min_size` vertices get the largest value of
//      their outside neighbours (<= lo), so they are `-` for every
//      threshold of the band;
//   2. then components of vertices with value <= hi, joined along grid
//      edges (2D neighbours: the table separates `-` corners that only share
//      a face diagonal), with fewer than `min_size` vertices get the
//      smallest value of their outside neighbours (> hi).
// So no `+` or `-` component smaller than `min_size` is left for any
// isovalue in the band. The grid is untouched; the result is a sparse
// overlay (value_overlay.h). A component without outside neighbours (the
// whole grid) is kept.
//
// Components are runs of labels per grid row joined by union-find with the
// rows before (one linear pass); only the small ones are visited vertex by
// vertex. Cost while it runs: two label bits per vertex, 16 bytes per run
// of consecutive inside vertices, 8 per row.
//
//   ARISO_ASSIGN_OR_RETURN(ValueOverlay overlay, RemoveSmallComponents(grid, {1000, 1200}, 100));
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "ariso/base/band.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/value_overlay.h"

namespace ariso {

// `min_size` <= 1 returns an empty overlay. Errors: Cancelled.
template <int D>
absl::StatusOr<ValueOverlay> RemoveSmallComponents(const Grid<D>& grid, const Band& band, int64_t min_size,
                                                   const Monitor* monitor = nullptr);

}  // namespace ariso
