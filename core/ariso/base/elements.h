// Mesh elements after hanging-vertex contraction (docs/design.md §2.3 step 4):
// degenerate boxes with 2^D corner slots, each naming a grid vertex by its
// linear index (x fastest, as Grid::Index). Slot c is the box corner c of
// box.h (bit a of c: high side along axis a), so an element reads like a
// grid cube, but some of its edges may have length zero (both slots name one
// vertex) and some may be diagonal.
//
// Cost: 4 * 2^D bytes per element (32 in 3D, 64 in 4D): a slot holds a
// 32-bit vertex id, so elements serve grids of at most kMaxElementVertices
// vertices (1625^3: Conform and ContractHangingVertices refuse larger ones).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/vertex_set.h"

namespace ariso {

template <int D>
using ElementCorners = std::array<uint32_t, (1 << D)>;

inline constexpr int64_t kMaxElementVertices = int64_t{std::numeric_limits<uint32_t>::max()} + 1;

// Vertex v (< kMaxElementVertices) as a corner slot.
inline uint32_t CornerSlot(int64_t v) { return static_cast<uint32_t>(v); }

// InvalidArgument unless elements can name every vertex of a grid of `dims`.
template <int D>
absl::Status CheckElementGrid(const std::array<int64_t, D>& dims) {
  int64_t n = 1;
  for (int64_t d : dims) n = d > 0 && n > kMaxElementVertices / d ? kMaxElementVertices + 1 : n * d;
  if (n <= kMaxElementVertices) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat("adaptive extraction handles grids of at most ", kMaxElementVertices,
                                                 " vertices (1625^3); this one has more: use full resolution"));
}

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
