// From a box partition to a crack-free mesh of elements (docs/design.md §2.3 and
// §2.3.1): balance (balance.h), preprocessing split (preprocess_split.h),
// hanging-vertex contraction (contract.h), with the fix of docs/design.md §2.3.1:
//
//   A move is sign-changing when its two ends have different signs for
//   some isovalue of the band; it gives the elements around it a labelling
//   their box never had. Which such moves stand is the MoveRule
//   (move_rule.h, docs/adaptive.md):
//   - kChecked: without a band the moved vertex must be simple for the
//     flip the move makes (simple_vertex.h) and the partition's boxes
//     around it must keep MP with it (topology); with or without one,
//     every element with a moved corner must pass the exact local check of
//     move_check.h (the surface manifold for every isovalue of the band);
//   - kStrict: none; kPaper: all (for comparison).
//   With an estimated `max_error` (a band or a cleanup, or 4D), a
//   sign-changing move must also stay within it (box_error.h). Where a
//   move may not stand, each box of the balanced partition that hosted it
//   is halved along the axes where the moved vertex is inside it; then
//   balance, split and contract again, until nothing is refused. Only
//   halving happens, so this ends (at worst at unit cubes, where nothing
//   hangs).
//
// With the error bound checked (`far`: 3D, no band, no cleanup,
// far_points.h), the surface of the elements is compared with the
// full-resolution one; around every vertex of either farther than the
// bound from the other, the boxes of the nearest ring of cubes that holds
// boxes larger than a cube are halved, until no vertex is farther.
//
// Rounds: the first splits and contracts the whole partition; after a
// refinement, a round computes again only what the halvings can have
// changed (docs/adaptive.md, "Rounds"): the split of the boxes within one
// ring of the changed ones, the moves of the vertices on those boxes and of
// the moves whose chain touches them. Split axes and moves are kept between
// rounds (pieces are never stored: preprocess_split.h's SplitPieces), so
// every round's partition, moves and elements are those a computation from
// scratch would give, and no round needs to confirm the others over the
// whole partition (one whose region holds more than a third of the boxes
// runs over all of them: there that costs less). The topology test (without a band) is taken again for the
// moves whose premise changed: the moved vertex, or an unsafe flip before it
// next to it or on a partition box around it. The move check and the error
// check wait for a round in which nothing was refused before them, and then
// check the elements that changed since they last ran (all, the first time),
// with the elements around them.
//
// Then the elements whose corners are all above the band's hi threshold or
// all at or below its lo threshold are dropped: they carry no surface for
// any isovalue in the band (the patch depends only on the corner signs).
//
// Memory: the kept elements (elements.h); while it runs, the BoxSet of the
// balanced boxes (balance.h: 29 bytes per box ever made and a BoxIndex),
// 2 more bytes per box (split axes), 16 bytes per moved vertex, four bits
// per grid vertex (moved, unsafe, queued, marked) and 4 bytes per 64 (the
// moved set's ranks), the elements checked at a time (the first time, a
// slab of at least 2^15 boxes and at most 2^15 elements to check once it
// has them, 96 bytes each with their neighbours) and the check's
// (move_check.h), and what `far` keeps.
//
//   ARISO_ASSIGN_OR_RETURN(ConformedMesh<3> mesh, Conform(grid, partition, flags));
#pragma once

#include <cstdint>
#include <functional>
#include <type_traits>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/base/box.h"
#include "ariso/base/elements.h"
#include "ariso/base/grid.h"
#include "ariso/base/mesh.h"
#include "ariso/base/monitor.h"
#include "ariso/base/move_rule.h"

namespace ariso {

// One balance-split-contract round of Conform: over every box (full) or
// around the boxes the last refinement changed (local).
struct ConformRound {
  bool full = false;
  int64_t boxes = 0;    // balanced boxes split and contracted
  int64_t refined = 0;  // boxes it had halved
  double seconds = 0;   // split, contraction, checks and the rebalance after
};

template <int D>
struct ConformedMesh {
  Elements<D> elements;        // the elements that can carry surface
  int64_t balanced_boxes = 0;  // boxes after the last balance
  int64_t pieces = 0;          // boxes after the preprocessing split (all elements)
  int64_t hanging_moved = 0;   // distinct vertices moved by the contraction
  int64_t refinements = 0;     // boxes halved because a move changed a sign
  std::vector<ConformRound> rounds;
  size_t memory_bytes() const { return elements.memory_bytes(); }
};

// The exact error check as Conform sees it (far_points.h builds one): the
// points where the surface of `elements` lies farther than the bound from
// the full-resolution one, among those `where` accepts.
template <int D>
using FarPointsCheck = std::function<absl::StatusOr<std::vector<Point<D>>>(
    const Elements<D>& elements, absl::FunctionRef<bool(const Point<D>&)> where)>;

// The error bound is either estimated, `max_error` (voxels, 0: none), or
// checked, `far` (empty: none); the pipeline (adaptive.h) gives one or the
// other. `partition` is taken by value: moved in, its boxes become the
// conforming step's own (24 bytes a box in 3D, 32 in 4D, held once, not
// twice). `balanced`, when given, receives the balanced partition the
// elements were split from (its boxes in the order of the elements'
// pieces). Errors: InvalidArgument for a grid of more than
// kMaxElementVertices vertices (elements.h); those of `far`; Cancelled.
template <int D>
absl::StatusOr<ConformedMesh<D>> Conform(const Grid<D>& grid, Partition<D> partition, const BandFlags<D>& flags,
                                         MoveRule rule = MoveRule::kChecked, double max_error = 0,
                                         const Monitor* monitor = nullptr,
                                         const std::type_identity_t<FarPointsCheck<D>>& far = {},
                                         Partition<D>* balanced = nullptr);

}  // namespace ariso
