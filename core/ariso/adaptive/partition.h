// The initial partition into boxes (docs/design.md §2.2, the paper's §6).
//
// The grid is cut into aligned top-level blocks of side `max_box`. Inside
// each, bottom up: an aligned 2^i-block takes the first candidate that
// succeeds among the whole block, its 2 halves along one axis, its 4 parts,
// ... (parts of sides 2^(i - j_a); fewest parts first, then the most cubic,
// then axis order), trying only candidates with fewer parts than the result
// its 2^D children already reached; a candidate succeeds when every part has
// the monotonicity property (monotonicity.h), no part's sides differ by more
// than `ratio`, no part of more than one cube meets the region of interest,
// no part's face on a unit face (below) is more than one cube's, and with a max_error no part's estimated error
// (box_error.h) exceeds it. Otherwise the block keeps its children's result. Blocks cut by the grid's end keep their
// children's result (grids need not be powers of two). Every box is dyadic and inside the grid.
//
// Parallel over top-level blocks (TBB); the boxes come in block order and
// are the same for any thread count. Scratch per thread: see
// monotonicity.h. Output: 8*D bytes per box (box.h).
//
//   ARISO_ASSIGN_OR_RETURN(Partition<3> p, ComputePartition(grid, flags, {.max_box = 8, .ratio = 4}));
#pragma once

#include <optional>

#include "absl/status/statusor.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/base/box.h"
#include "ariso/base/monitor.h"
#include "ariso/base/move_rule.h"

namespace ariso {

template <int D>
struct PartitionOptions {
  int max_box = 8;  // largest box side in cubes: a power of two, 1..kMaxBlock
  int ratio = 4;    // largest over smallest side of a box, >= 1
  // Region of interest in grid vertex coordinates: cubes inside stay unit
  // cubes. For D = 4 the last axis is time.
  std::optional<Box<D>> roi = std::nullopt;
  // Faces of the grid, [axis][0: low end, 1: high end], cut into unit
  // squares: a box touching one has a face of one cube there (it may reach
  // deeper, within `ratio`). These are the faces a brick shares with its
  // neighbours (bricked.h), so that both sides make the same vertices there.
  std::array<std::array<bool, 2>, D> unit_faces{};
  MoveRule move_rule = MoveRule::kChecked;
  // Voxels, 0: no bound. A box is merged only where its surface lies
  // within this of the full-resolution one by the estimate of box_error.h,
  // for every isovalue of the band. (Where the bound is checked exactly,
  // far_points.h, the pipeline gives the partition 0 and Conform the check.)
  double max_error = 0;
};

// `grid` is the one `flags` was made from (its values serve the error
// bound). Errors: InvalidArgument for a bad max_box, ratio, max_error or
// ROI (empty, or outside the grid); Cancelled.
template <int D>
absl::StatusOr<Partition<D>> ComputePartition(const Grid<D>& grid, const BandFlags<D>& flags,
                                              const PartitionOptions<D>& options, const Monitor* monitor = nullptr);

template <int D>
absl::Status CheckPartitionOptions(const std::array<int64_t, D>& dims, const PartitionOptions<D>& options);

}  // namespace ariso
