// Balancing a box partition (DESIGN.md §2.3 steps 1-2, the paper's §5):
// split boxes in halves until
//   1. no partial overlaps: where two boxes touch, their contact is a face
//      of at least one of them (anisotropic dyadic boxes can break this:
//      [0,2]x[0,4]x[0,1] against [2,4]x[0,1]x[0,4]);
//   2. 2:1 balance: where an edge of one box properly contains an edge of
//      another, it is exactly twice as long.
// A box that breaks a condition against a neighbour is halved along the
// axis where it is the larger one; its neighbours are checked again. Only
// halving happens, so boxes stay dyadic and the loop ends.
//
// Serial; extra memory: a BoxIndex (4 bytes per cube) and a flag per box.
//
//   ARISO_ASSIGN_OR_RETURN(Partition<3> balanced, Balance(partition));
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/box.h"
#include "ariso/monitor.h"

namespace ariso {

// `seeds`, when given, lists the only boxes (indices into `partition`) that
// may break a condition: the others are known to be balanced among
// themselves; the seeds and their neighbours are checked first. Errors:
// Cancelled. `changed`, when given, receives the indices (into the result) of
// the boxes that are seeds or were made by halving: every other box of the
// result is a box of `partition` that no step touched.
template <int D>
absl::StatusOr<Partition<D>> Balance(const Partition<D>& partition, const Monitor* monitor = nullptr,
                                     const std::vector<int32_t>* seeds = nullptr,
                                     std::vector<int32_t>* changed = nullptr);

}  // namespace ariso
