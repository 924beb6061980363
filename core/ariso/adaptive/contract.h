// Hanging-vertex contraction (docs/design.md §2.3 step 4 and §2.3.1, the paper's
// §5) of a split partition (preprocess_split.h).
//
// A vertex hangs when it lies in the interior of a face (of any dimension
// >= 1) of some box that does not have it as a vertex. It moves to the
// lowest-coordinate corner of the largest such face (most dimensions, then
// most cubes; ties: the lower box index). The paper says a target never
// hangs itself; it can (docs/design.md §2.3.1), so moves are followed
// transitively until the target does not hang (every coordinate only
// decreases, so this ends). Each box becomes an element whose corner slots
// name the final targets.
//
// Parallel over distinct vertices (TBB), same result for any thread count.
// Extra memory: a bit per grid vertex and 12 bytes per candidate vertex
// (and what each entry point below says).
//
//   const Contraction<3> c = ContractHangingVertices(split.pieces);
//   // c.elements.corners[k] belongs to split.pieces.boxes[k]
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/adaptive/preprocess_split.h"
#include "ariso/base/box.h"
#include "ariso/base/box_index.h"
#include "ariso/base/elements.h"
#include "ariso/base/monitor.h"

namespace ariso {

template <int D>
struct Move {
  Coord<D> from;  // the hanging vertex
  Coord<D> to;    // where it ends after every chained move
  int32_t host;   // the box whose face held `from` (first move)
};

template <int D>
struct Contraction {
  Elements<D> elements;        // one per input box, in input order
  std::vector<Move<D>> moves;  // one per moved vertex, sorted by `from` (x fastest)
};

// Every box corner may hang; it builds an index of `pieces` (box_index.h).
// Cancelled when the monitor asks (both overloads).
template <int D>
absl::StatusOr<Contraction<D>> ContractHangingVertices(const Partition<D>& pieces, const Monitor* monitor = nullptr);

// The pieces of `split`, where only `split.created` may hang; `boxes` names
// for each cube the box of the partition `split` was cut from (its ids are
// `split.parent`'s) that owns it, so no index of the pieces is built: a
// cube's piece is found among its box's at most 2^D (cubes of boxes `split`
// did not cover have none). Extra memory: 4 bytes per box of that partition.
template <int D>
absl::StatusOr<Contraction<D>> ContractHangingVertices(const SplitPartition<D>& split, const BoxIndex<D>& boxes,
                                                       const Monitor* monitor = nullptr);

}  // namespace ariso
