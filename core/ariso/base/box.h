// Boxes and box partitions of a grid (docs/design.md §2.2-2.3), shared by the
// partition, the conforming steps and their tests.
//
// A Box<D> is an axis-parallel union of grid cubes given by the integer
// vertex coordinates of its lowest and highest corners, lo[a] < hi[a]. The
// partitions built by ariso hold dyadic boxes: along each axis the size is a
// power of two 2^k and lo is a multiple of 2^k. A Partition<D> covers every
// cube of a grid with `dims` vertices exactly once.
//
// Cost: 8*D bytes per box (24 in 3D, 32 in 4D).
//
//   Box<3> b{{0, 0, 0}, {4, 2, 2}};          // 4 x 2 x 2 cubes
//   int64_t n = b.num_cubes();               // 16
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ariso/base/grid_index.h"

namespace ariso {

template <int D>
using Coord = std::array<int32_t, D>;

template <int D>
struct Box {
  Coord<D> lo{};
  Coord<D> hi{};

  int32_t size(int a) const { return hi[a] - lo[a]; }
  int64_t num_cubes() const {
    int64_t n = 1;
    for (int a = 0; a < D; ++a) n *= size(a);
    return n;
  }
  bool is_unit() const { return num_cubes() == 1; }
  // Corner c: bit a of c picks hi (1) or lo (0) along axis a.
  Coord<D> corner(int c) const {
    Coord<D> p{};
    for (int a = 0; a < D; ++a) p[a] = (c >> a & 1) ? hi[a] : lo[a];
    return p;
  }
  // Bit set of the axes along which v lies strictly inside the box. For a
  // vertex in the box's closure, 0 means v is one of its corners.
  unsigned InteriorAxes(const Coord<D>& v) const {
    unsigned axes = 0;
    for (int a = 0; a < D; ++a) {
      if (lo[a] < v[a] && v[a] < hi[a]) axes |= 1u << a;
    }
    return axes;
  }
  // True when the open boxes intersect (they share at least one cube).
  bool Overlaps(const Box& o) const {
    for (int a = 0; a < D; ++a) {
      if (lo[a] >= o.hi[a] || o.lo[a] >= hi[a]) return false;
    }
    return true;
  }
  bool operator==(const Box&) const = default;
};

// The piece of `box` halved along every axis in the bit set `axes` (each
// of those sides must be even) on the high side along the axes of `pick`
// (a subset of `axes`) and on the low side along the others.
template <int D>
Box<D> PieceOf(const Box<D>& box, unsigned axes, unsigned pick) {
  Box<D> piece = box;
  for (int a = 0; a < D; ++a) {
    if (axes >> a & 1) (pick >> a & 1 ? piece.lo[a] : piece.hi[a]) = box.lo[a] + box.size(a) / 2;
  }
  return piece;
}

// Appends the 2^popcount(axes) pieces of `box` halved along `axes`, in
// increasing `pick` (low pieces first).
template <int D>
void AppendPieces(const Box<D>& box, unsigned axes, std::vector<Box<D>>& out) {
  for (unsigned pick = 0; pick < (1u << D); ++pick) {
    if ((pick & ~axes) == 0) out.push_back(PieceOf(box, axes, pick));
  }
}

// Calls f(c) for the lowest vertex c of every cube of `box`, x fastest.
template <int D, class F>
void ForEachCube(const Box<D>& box, F&& f) {
  ForEachIn(box.lo, box.hi, f);
}

// Linear id of grid vertex v (x fastest, as Grid::Index) in a grid with
// `dims` vertices, and back.
template <int D>
int64_t VertexId(const std::array<int64_t, D>& dims, const Coord<D>& v) {
  return LinearId(dims, v);
}
template <int D>
Coord<D> VertexCoord(const std::array<int64_t, D>& dims, int64_t id) {
  return CoordsOf<int32_t>(dims, id);
}

template <int D>
struct Partition {
  std::array<int64_t, D> dims{};  // grid vertex counts
  std::vector<Box<D>> boxes;
  size_t memory_bytes() const { return boxes.size() * sizeof(Box<D>); }
};

}  // namespace ariso
