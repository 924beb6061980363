// Balancing a box partition (docs/design.md §2.3 steps 1-2, the paper's §5):
// split boxes in halves until
//   1. no partial overlaps: where two boxes touch, their contact is a face
//      of at least one of them (anisotropic dyadic boxes can break this:
//      [0,2]x[0,4]x[0,1] against [2,4]x[0,1]x[0,4]);
//   2. 2:1 balance: where an edge of one box properly contains an edge of
//      another, it is exactly twice as long.
// A box that breaks a condition against a neighbour is halved along the
// axis where it is the larger one, and its halves are checked again; a box
// that stays looks both ways, queueing a neighbour that must split because
// of it. Only halving happens, so boxes stay dyadic and the loop ends.
//
// In waves: the boxes of a wave are checked in parallel against the
// partition as the wave found it (TBB), then halved in id order, each
// checked once more against the halvings before it; the halves and the
// queued neighbours are the next wave. The result is the same for any
// thread count. Memory: a BoxIndex (box_index.h) and 2*D*4 + 6 bytes per
// box ever made. Conform (conform.h) keeps a BoxSet across its rounds and
// rebalances it in place after each refinement; the others call Balance.
//
//   ARISO_ASSIGN_OR_RETURN(Partition<3> balanced, Balance(partition));
#pragma once

#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/box.h"
#include "ariso/base/box_index.h"
#include "ariso/base/monitor.h"

namespace ariso {

// Every box ever made while balancing; the alive ones form the partition,
// and the index names an alive box for each cube.
template <int D>
struct BoxSet {
  // Stops early (an incomplete set) when `monitor` cancels. The boxes of a
  // partition moved in become the set's, not copied.
  explicit BoxSet(Partition<D> partition, const Monitor* monitor = nullptr)
      : boxes(std::move(partition.boxes)), alive(boxes.size(), 1), root(boxes.size()), index(partition.dims) {
    std::iota(root.begin(), root.end(), 0);
    for (size_t i = 0; i < boxes.size(); ++i) {
      if ((i & 4095) == 0 && IsCancelled(monitor)) break;
      index.Assign(boxes[i], static_cast<int32_t>(i));
    }
  }
  int32_t Add(const Box<D>& box, int32_t root_id) {
    const auto id = static_cast<int32_t>(boxes.size());
    boxes.push_back(box);
    alive.push_back(1);
    root.push_back(root_id);
    index.Assign(box, id);
    return id;
  }
  // Halves box `id` along `axes` (a bit set), appending the pieces' ids.
  void Halve(int32_t id, unsigned axes, std::vector<int32_t>& pieces) {
    alive[static_cast<size_t>(id)] = 0;
    const Box<D> box = boxes[static_cast<size_t>(id)];  // Add may move the array
    for (unsigned pick = 0; pick < (1u << D); ++pick) {
      if ((pick & ~axes) == 0) pieces.push_back(Add(PieceOf(box, axes, pick), root[static_cast<size_t>(id)]));
    }
  }
  std::vector<int32_t> AliveIds() const {
    std::vector<int32_t> ids;
    for (size_t i = 0; i < boxes.size(); ++i) {
      if (alive[i]) ids.push_back(static_cast<int32_t>(i));
    }
    return ids;
  }

  std::vector<Box<D>> boxes;
  std::vector<uint8_t> alive;
  std::vector<int32_t> root;  // the box of the partition each one was cut from
  BoxIndex<D> index;
};

// Halves alive boxes of `set` until both conditions hold. `seeds`, when
// given, lists the only boxes that may break a condition (the others are
// balanced among themselves); only they form the first wave.
// `changed`, when given, receives the seeds still alive and every box made,
// alive. Errors: Cancelled.
template <int D>
absl::Status Rebalance(BoxSet<D>& set, const Monitor* monitor = nullptr, const std::vector<int32_t>* seeds = nullptr,
                       std::vector<int32_t>* changed = nullptr);

// The balanced partition of `partition`. Errors: Cancelled.
template <int D>
absl::StatusOr<Partition<D>> Balance(const Partition<D>& partition, const Monitor* monitor = nullptr);

}  // namespace ariso
