// Numbering of the corners and edges of the unit D-cube (D = 3, 4), shared by
// the table generator, the lookup tables and extraction.
//
// Corner c (0 <= c < 2^D) sits at coordinates (bit 0 of c, bit 1 of c, ...):
// bit a of c is the corner's coordinate along axis a.
//
// Edges are numbered in the global *pulling order* of docs/design.md §2.4: sorted
// by their lower corner's coordinates, lexicographically with axis 0 first,
// then by axis. The order is translation invariant, so two cubes sharing a
// facet order the facet's edges alike; triangulating every patch polygon from
// its least edge makes neighbouring patches agree.
//
//   constexpr auto& edges = CubeEdges<4>();   // 32 edges
//   int lo = edges[e].lo, hi = edges[e].hi, axis = edges[e].axis;
#pragma once

#include <array>
#include <cstdint>

namespace ariso {

struct CubeEdge {
  uint8_t lo;  // corner with the lower coordinate along `axis`
  uint8_t hi;  // lo + (1 << axis)
  uint8_t axis;
};

template <int D>
inline constexpr int kCubeCorners = 1 << D;

template <int D>
inline constexpr int kCubeEdges = D << (D - 1);

namespace internal {
template <int D>
constexpr std::array<CubeEdge, kCubeEdges<D>> MakeCubeEdges() {
  std::array<CubeEdge, kCubeEdges<D>> edges{};
  int n = 0;
  // Lexicographic on coordinates with axis 0 most significant: walk corners
  // by their bit-reversed index, then axes in order.
  for (int key = 0; key < kCubeCorners<D>; ++key) {
    int corner = 0;
    for (int a = 0; a < D; ++a) {
      if (key & (1 << (D - 1 - a))) corner |= 1 << a;
    }
    for (int a = 0; a < D; ++a) {
      if (corner & (1 << a)) continue;
      edges[n++] =
          CubeEdge{static_cast<uint8_t>(corner), static_cast<uint8_t>(corner | (1 << a)), static_cast<uint8_t>(a)};
    }
  }
  return edges;
}

template <int D>
inline constexpr std::array<CubeEdge, kCubeEdges<D>> kCubeEdgeList = MakeCubeEdges<D>();
}  // namespace internal

template <int D>
constexpr const std::array<CubeEdge, kCubeEdges<D>>& CubeEdges() {
  return internal::kCubeEdgeList<D>;
}

// The edge joining corners `lo` and `lo | (1 << axis)`, or -1 if `lo` has bit
// `axis` set.
template <int D>
constexpr int CubeEdgeIndex(int lo, int axis) {
  for (int e = 0; e < kCubeEdges<D>; ++e) {
    if (CubeEdges<D>()[e].lo == lo && CubeEdges<D>()[e].axis == axis) return e;
  }
  return -1;
}

}  // namespace ariso
