#include "ariso/preprocess_split.h"

#include <tbb/parallel_for.h>

#include "ariso/box_index.h"

namespace ariso {
namespace {

// Axes along which some edge of `box` has a neighbour's vertex at its midpoint.
template <int D>
unsigned AxesToSplit(const BoxIndex<D>& index, const std::vector<Box<D>>& boxes, const Box<D>& box) {
  unsigned axes = 0;
  std::array<int32_t, (1 << D)> around{};
  for (int a = 0; a < D; ++a) {
    if (box.size(a) < 2) continue;
    for (int c = 0; c < (1 << D) && !(axes >> a & 1); ++c) {
      if (c >> a & 1) continue;  // one corner per edge along a: its low end
      Coord<D> mid = box.corner(c);
      mid[a] += box.size(a) / 2;
      const int n = index.BoxesAt(mid, around);
      for (int k = 0; k < n; ++k) {
        if (boxes[static_cast<size_t>(around[k])].InteriorAxes(mid) == 0) {  // mid is one of its corners
          axes |= 1u << a;
          break;
        }
      }
    }
  }
  return axes;
}

}  // namespace

template <int D>
SplitPartition<D> PreprocessSplit(const Partition<D>& balanced) {
  const auto& boxes = balanced.boxes;
  BoxIndex<D> index(balanced.dims);
  for (size_t i = 0; i < boxes.size(); ++i) index.Assign(boxes[i], static_cast<int32_t>(i));
  SplitPartition<D> out;
  out.pieces.dims = balanced.dims;
  std::vector<unsigned> axes(boxes.size());
  tbb::parallel_for(size_t{0}, boxes.size(), [&](size_t i) { axes[i] = AxesToSplit(index, boxes, boxes[i]); });
  for (size_t i = 0; i < boxes.size(); ++i) {
    AppendPieces(boxes[i], axes[i], out.pieces.boxes);
    out.parent.resize(out.pieces.boxes.size(), static_cast<int32_t>(i));
  }
  return out;
}

template SplitPartition<3> PreprocessSplit<3>(const Partition<3>&);
template SplitPartition<4> PreprocessSplit<4>(const Partition<4>&);

}  // namespace ariso
