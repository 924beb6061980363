#include "ariso/adaptive/preprocess_split.h"

#include <algorithm>
#include <type_traits>

#include <tbb/parallel_for.h>

namespace ariso {

// Axes along which some edge of `box` has a neighbour's vertex at its midpoint.
template <int D>
unsigned SplitAxes(const BoxIndex<D>& index, const std::vector<Box<D>>& boxes, const Box<D>& box) {
  // Whether a box owning one of the cubes around p outside `box` has p as a
  // corner (the cubes inside are box's, whose corner p is not).
  const auto corner_of_neighbour = [&](const Coord<D>& p) {
    int32_t last = -1;
    for (int d = 0; d < (1 << D); ++d) {
      bool inside = true;
      for (int a = 0; a < D && inside; ++a) {
        const int32_t c = p[a] - (d >> a & 1);
        inside = box.lo[a] <= c && c < box.hi[a];
      }
      if (inside) continue;
      const int32_t id = index.OwnerAround(p, d);
      if (id < 0 || id == last) continue;  // neighbouring cubes often share a box
      last = id;
      if (boxes[static_cast<size_t>(id)].InteriorAxes(p) == 0) return true;
    }
    return false;
  };
  unsigned axes = 0;
  for (int a = 0; a < D; ++a) {
    if (box.size(a) < 2) continue;
    for (int c = 0; c < (1 << D) && !(axes >> a & 1); ++c) {
      if (c >> a & 1) continue;  // one corner per edge along a: its low end
      Coord<D> mid = box.corner(c);
      mid[a] += box.size(a) / 2;
      if (corner_of_neighbour(mid)) axes |= 1u << a;
    }
  }
  return axes;
}

// A lattice point with a midpoint coordinate on some split axis and an end
// coordinate on some axis.
template <int D>
void AppendCreated(const Box<D>& box, unsigned axes, const std::type_identity_t<std::array<int64_t, D>>& dims,
                   std::vector<int64_t>& out) {
  if (axes == 0) return;
  int count = 1;
  for (int a = 0; a < D; ++a) count *= 3;
  for (int code = 0; code < count; ++code) {
    Coord<D> v{};
    bool mid = false, end = false, valid = true;
    for (int a = 0, rest = code; a < D; ++a, rest /= 3) {
      const int pick = rest % 3;  // 0: lo, 1: mid, 2: hi
      if (pick == 1 && !(axes >> a & 1)) valid = false;
      mid |= pick == 1;
      end |= pick != 1;
      v[a] = pick == 0 ? box.lo[a] : pick == 2 ? box.hi[a] : box.lo[a] + box.size(a) / 2;
    }
    if (valid && mid && end) out.push_back(VertexId<D>(dims, v));
  }
}

template <int D>
SplitPartition<D> PreprocessSplit(const Partition<D>& balanced) {
  const BoxIndex<D> index(balanced);
  SplitPartition<D> out;
  out.pieces.dims = balanced.dims;
  std::vector<unsigned> axes(balanced.boxes.size());
  tbb::parallel_for(size_t{0}, axes.size(),
                    [&](size_t k) { axes[k] = SplitAxes(index, balanced.boxes, balanced.boxes[k]); });
  for (size_t k = 0; k < axes.size(); ++k) {
    AppendPieces(balanced.boxes[k], axes[k], out.pieces.boxes);
    out.parent.resize(out.pieces.boxes.size(), static_cast<int32_t>(k));
  }
  return out;
}

template SplitPartition<3> PreprocessSplit<3>(const Partition<3>&);
template SplitPartition<4> PreprocessSplit<4>(const Partition<4>&);
template unsigned SplitAxes<3>(const BoxIndex<3>&, const std::vector<Box<3>>&, const Box<3>&);
template unsigned SplitAxes<4>(const BoxIndex<4>&, const std::vector<Box<4>>&, const Box<4>&);
template void AppendCreated<3>(const Box<3>&, unsigned, const std::array<int64_t, 3>&, std::vector<int64_t>&);
template void AppendCreated<4>(const Box<4>&, unsigned, const std::array<int64_t, 4>&, std::vector<int64_t>&);

}  // namespace ariso
