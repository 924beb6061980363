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

#include <bit>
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

// One move of vertex v among `pieces`, which names the piece owning each
// cube (`int64_t OwnerAround(v, d)`, as BoxIndex's, -1 for none) and its
// box (`Box<D> Piece(id)`): the lowest corner of the largest face holding v
// in its interior goes to `target`, and that face's piece is returned; -1
// when v does not hang. Ties go to the lower piece id, so the result does
// not depend on the scan order.
template <int D, class Pieces>
int64_t HangingStep(const Pieces& pieces, const Coord<D>& v, Coord<D>& target) {
  int64_t host = -1, last = -1;
  int best_dim = 0;
  int64_t best_cubes = 0;
  Box<D> best{};
  unsigned best_axes = 0;
  for (int d = 0; d < (1 << D); ++d) {
    const int64_t id = pieces.OwnerAround(v, d);
    if (id < 0 || id == last) continue;  // neighbouring cubes often share a piece
    last = id;
    const Box<D> q = pieces.Piece(id);
    const unsigned axes = q.InteriorAxes(v);
    if (axes == 0) continue;
    const int dim = std::popcount(axes);
    int64_t cubes = 1;
    for (int a = 0; a < D; ++a) {
      if (axes >> a & 1) cubes *= q.size(a);
    }
    if (dim < best_dim || (dim == best_dim && (cubes < best_cubes || (cubes == best_cubes && id > host)))) continue;
    best_dim = dim;
    best_cubes = cubes;
    best_axes = axes;
    best = q;
    host = id;
  }
  if (host < 0) return -1;
  target = v;
  for (int a = 0; a < D; ++a) {
    if (best_axes >> a & 1) target[a] = best.lo[a];
  }
  return host;
}

// The moves of v followed until the target does not hang (every coordinate
// only decreases, so this ends): the first move's piece, or -1 when v does
// not hang; `to` receives the last target and `steps` the moves made.
template <int D, class Pieces>
int64_t FollowMoves(const Pieces& pieces, const Coord<D>& v, Coord<D>& to, int& steps) {
  Coord<D> at = v, next{};
  int64_t first = -1;
  steps = 0;
  for (int64_t h = HangingStep<D>(pieces, at, next); h >= 0; h = HangingStep<D>(pieces, at, next)) {
    if (first < 0) first = h;
    at = next;
    ++steps;
  }
  to = at;
  return first;
}

// Every box corner may hang; it builds an index of `pieces` (box_index.h).
// InvalidArgument for a grid of more than kMaxElementVertices vertices
// (elements.h); Cancelled when the monitor asks. (Conform follows the moves of the
// vertices a split made itself, with HangingStep over SplitPieces.)
template <int D>
absl::StatusOr<Contraction<D>> ContractHangingVertices(const Partition<D>& pieces, const Monitor* monitor = nullptr);

}  // namespace ariso
