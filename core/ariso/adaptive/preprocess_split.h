// The preprocessing split (docs/design.md §2.3 step 3, the paper's §5): every box
// edge whose interior holds a vertex of a neighbour is split by the
// hyperplane through that vertex perpendicular to the edge. In a balanced
// partition (balance.h) such a vertex is the edge's midpoint, so a box is
// halved along each axis that has one, into up to 2^D pieces. Afterwards no
// vertex of the balanced partition hangs; only vertices made by the splits
// can (contract.h moves them).
//
// Parallel over boxes (TBB), same result for any thread count. Extra
// memory: a BoxIndex (box_index.h).
//
//   const SplitPartition<3> split = PreprocessSplit(balanced);
//   // split.pieces.boxes[k] lies inside balanced.boxes[split.parent[k]]
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/box.h"
#include "ariso/base/box_index.h"
#include "ariso/base/monitor.h"

namespace ariso {

template <int D>
struct SplitPartition {
  Partition<D> pieces;
  std::vector<int32_t> parent;  // per piece: index of its box in the input
  // The vertices the split made on the boundary of their box, as linear
  // grid vertex ids (x fastest), sorted, each once: the only vertices that
  // can hang (a vertex the split made inside its box is a corner of every
  // piece around it).
  std::vector<int64_t> created;
};

template <int D>
SplitPartition<D> PreprocessSplit(const Partition<D>& balanced);

// The same for the boxes `which` of `boxes` only, with `index` naming the
// box (in `boxes`) that owns each cube; `parent` then holds ids in `boxes`.
// No extra memory beyond the output. Cancelled when the monitor asks.
template <int D>
absl::StatusOr<SplitPartition<D>> PreprocessSplit(const std::vector<Box<D>>& boxes, const BoxIndex<D>& index,
                                                  const std::vector<int32_t>& which, const Monitor* monitor = nullptr);

}  // namespace ariso
