// Hanging-vertex contraction (DESIGN.md §2.3 step 4 and §2.3.1, the paper's
// §5) of a split partition (preprocess_split.h).
//
// A vertex hangs when it lies in the interior of a face (of any dimension
// >= 1) of some box that does not have it as a vertex. It moves to the
// lowest-coordinate corner of the largest such face (most dimensions, then
// most cubes; ties: the lower box index). The paper says a target never
// hangs itself; it can (DESIGN.md §2.3.1), so moves are followed
// transitively until the target does not hang (every coordinate only
// decreases, so this ends). Each box becomes an element whose corner slots
// name the final targets.
//
// Parallel over distinct vertices (TBB), same result for any thread count.
// Extra memory: a BoxIndex (4 bytes per cube), a bit per grid vertex, and
// 12 bytes per candidate vertex.
//
//   const Contraction<3> c = ContractHangingVertices(split.pieces);
//   // c.elements.corners[k] belongs to split.pieces.boxes[k]
#pragma once

#include <cstdint>
#include <vector>

#include "ariso/box.h"
#include "ariso/box_index.h"
#include "ariso/elements.h"
#include "ariso/monitor.h"

namespace ariso {

template <int D>
struct Move {
  Coord<D> from;  // the hanging vertex
  Coord<D> to;    // where it ends after every chained move
  int32_t host;   // the box whose face held `from` (first move)
};

template <int D>
struct Contraction {
  Elements<D> elements;         // one per input box, in input order
  std::vector<Move<D>> moves;   // one per moved vertex, sorted by `from` (x fastest)
};

// `scratch`, when given, is an index of the grid with no owners: it is used
// instead of a new one (so a caller contracting many small partitions pays
// per box, not per grid cube) and left with no owners again. `candidates`,
// when given, lists (sorted linear vertex ids, x fastest) the only vertices
// that may hang, e.g. SplitPartition::created; by default every box corner
// is checked. When `monitor` cancels, the result is incomplete (the caller
// checks the monitor).
template <int D>
Contraction<D> ContractHangingVertices(const Partition<D>& pieces, BoxIndex<D>* scratch = nullptr,
                                       const std::vector<int64_t>* candidates = nullptr,
                                       const Monitor* monitor = nullptr);

}  // namespace ariso
