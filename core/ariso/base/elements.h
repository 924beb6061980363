// Mesh elements after hanging-vertex contraction (docs/design.md §2.3 step 4):
// degenerate boxes with 2^D corner slots, each naming a grid vertex by its
// linear index (x fastest, as Grid::Index). Slot c is the box corner c of
// box.h (bit a of c: high side along axis a), so an element reads like a
// grid cube, but some of its edges may have length zero (both slots name one
// vertex) and some may be diagonal.
//
// Cost: 8 * 2^D bytes per element (64 in 3D, 128 in 4D).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ariso/base/vertex_set.h"

namespace ariso {

template <int D>
using ElementCorners = std::array<int64_t, (1 << D)>;

template <int D>
struct Elements {
  std::array<int64_t, D> dims{};  // grid vertex counts
  std::vector<ElementCorners<D>> corners;
  size_t memory_bytes() const { return corners.size() * sizeof(ElementCorners<D>); }
};

// How many distinct corners of `e` are in `set` (slots may repeat a vertex).
template <int D>
int DistinctCornersIn(const ElementCorners<D>& e, const VertexSet& set) {
  int n = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    if (!set.Contains(e[i])) continue;
    bool repeat = false;
    for (size_t j = 0; j < i && !repeat; ++j) repeat = e[j] == e[i];
    n += !repeat;
  }
  return n;
}

}  // namespace ariso
