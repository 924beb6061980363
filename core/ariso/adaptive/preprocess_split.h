// The preprocessing split (docs/design.md §2.3 step 3, the paper's §5): every box
// edge whose interior holds a vertex of a neighbour is split by the
// hyperplane through that vertex perpendicular to the edge. In a balanced
// partition (balance.h) such a vertex is the edge's midpoint, so a box is
// halved along each axis that has one, into up to 2^D pieces. Afterwards no
// vertex of the balanced partition hangs; only vertices made by the splits
// can (contract.h moves them).
//
// Parallel over boxes (TBB), same result for any thread count. Extra
// memory: a BoxIndex (box_index.h), and 4 bytes per box.
//
//   const SplitPartition<3> split = PreprocessSplit(balanced);
//   // split.pieces.boxes[k] lies inside balanced.boxes[split.parent[k]]
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "ariso/base/box.h"
#include "ariso/base/box_index.h"

namespace ariso {

template <int D>
struct SplitPartition {
  Partition<D> pieces;
  std::vector<int32_t> parent;  // per piece: index of its box in the input
};

template <int D>
SplitPartition<D> PreprocessSplit(const Partition<D>& balanced);

// The same, a box at a time, for a partition that changes (conform.h): the
// axes along which `box` is halved, where `index` names the box of `boxes`
// owning each cube; the vertices that halving `box` along `axes` makes on
// its boundary (linear ids, appended: the only vertices that can hang, for
// one the split makes inside its box is a corner of every piece around
// it); and the
// pieces, never stored: piece `box id * 2^D + pick` is the part of box `id`
// on the high side along the axes of `pick` (a subset of its split axes)
// and on the low side along its other split axes. Piece ids grow with box
// ids, and for one box in the order PreprocessSplit lists its pieces.
template <int D>
unsigned SplitAxes(const BoxIndex<D>& index, const std::vector<Box<D>>& boxes, const Box<D>& box);
template <int D>
void AppendCreated(const Box<D>& box, unsigned axes, const std::type_identity_t<std::array<int64_t, D>>& dims,
                   std::vector<int64_t>& out);

template <int D>
class SplitPieces {
 public:
  // `axes[id]`: the split axes of box id, for every box `index` names.
  SplitPieces(const std::vector<Box<D>>& boxes, const BoxIndex<D>& index, const std::vector<uint8_t>& axes)
      : boxes_(boxes), index_(index), axes_(axes) {}
  static int32_t BoxOf(int64_t piece) { return static_cast<int32_t>(piece >> D); }
  // The piece owning cube d around vertex v (as BoxIndex::OwnerAround), -1 outside the grid.
  int64_t OwnerAround(const Coord<D>& v, int d) const {
    Coord<D> c = v;
    for (int a = 0; a < D; ++a) c[a] -= d >> a & 1;
    const int32_t id = index_.Owner(c);
    if (id < 0) return -1;
    const Box<D>& box = boxes_[static_cast<size_t>(id)];
    const unsigned axes = axes_[static_cast<size_t>(id)];
    int64_t pick = 0;
    for (int a = 0; a < D; ++a) {
      if ((axes >> a & 1) && c[a] >= box.lo[a] + box.size(a) / 2) pick |= int64_t{1} << a;
    }
    return int64_t{id} << D | pick;
  }
  Box<D> Piece(int64_t piece) const {
    const auto id = static_cast<size_t>(BoxOf(piece));
    return PieceOf(boxes_[id], axes_[id], static_cast<unsigned>(piece & ((1 << D) - 1)));
  }

 private:
  const std::vector<Box<D>>& boxes_;
  const BoxIndex<D>& index_;
  const std::vector<uint8_t>& axes_;
};

}  // namespace ariso
