// Partitions built by hand and independent checks of their conditions
// (docs/design.md §2.3), for the adaptive steps' tests and the regression cases.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "ariso/base/box.h"

namespace ariso::testing {

// A partition of a grid with `dims` vertices: `boxes`, then unit cubes
// everywhere else.
template <int D>
Partition<D> WithUnitCubes(const std::array<int64_t, D>& dims, std::vector<Box<D>> boxes) {
  Partition<D> p;
  p.dims = dims;
  p.boxes = boxes;
  Box<D> all;
  for (int a = 0; a < D; ++a) all.hi[a] = static_cast<int32_t>(dims[a] - 1);
  ForEachCube(all, [&](const Coord<D>& c) {
    Box<D> cube{c, c};
    for (int a = 0; a < D; ++a) ++cube.hi[a];
    bool covered = false;
    for (const auto& b : boxes) covered |= b.Overlaps(cube);
    if (!covered) p.boxes.push_back(cube);
  });
  return p;
}

// Independent checks of the conditions of docs/design.md §2.3, pair by pair.
template <int D>
bool Touch(const Box<D>& p, const Box<D>& q) {
  for (int a = 0; a < D; ++a) {
    if (p.hi[a] < q.lo[a] || q.hi[a] < p.lo[a]) return false;
  }
  return !p.Overlaps(q);
}
// The contact of two touching boxes is a face of p when, on every axis, the
// contact interval is p's whole interval or one of its ends.
template <int D>
bool ContactIsFaceOf(const Box<D>& p, const Box<D>& q) {
  for (int a = 0; a < D; ++a) {
    const int32_t lo = std::max(p.lo[a], q.lo[a]), hi = std::min(p.hi[a], q.hi[a]);
    const bool whole = lo == p.lo[a] && hi == p.hi[a];
    const bool end = lo == hi && (lo == p.lo[a] || lo == p.hi[a]);
    if (!whole && !end) return false;
  }
  return true;
}
template <int D>
int64_t PartialOverlaps(const Partition<D>& part) {
  int64_t n = 0;
  for (const auto& p : part.boxes) {
    for (const auto& q : part.boxes) {
      if (&p < &q && Touch(p, q) && !ContactIsFaceOf(p, q) && !ContactIsFaceOf(q, p)) ++n;
    }
  }
  return n;
}
// Pairs where an edge of p properly contains an edge of q more than twice shorter.
template <int D>
int64_t UnbalancedEdges(const Partition<D>& part) {
  int64_t n = 0;
  for (const auto& p : part.boxes) {
    for (const auto& q : part.boxes) {
      if (&p == &q || !Touch(p, q)) continue;
      for (int a = 0; a < D; ++a) {
        if (!(p.lo[a] <= q.lo[a] && q.hi[a] <= p.hi[a] && q.size(a) < p.size(a))) continue;
        for (int c = 0; c < (1 << D); ++c) {  // does an a-edge of q lie on an a-edge line of p?
          const Coord<D> qc = q.corner(c);
          bool on = true;
          for (int b = 0; b < D && on; ++b) on = b == a || qc[b] == p.lo[b] || qc[b] == p.hi[b];
          if (on && p.size(a) > 2 * q.size(a)) ++n;
        }
      }
    }
  }
  return n;
}
template <int D>
bool Covers(const Partition<D>& part) {
  int64_t cubes = 1, sum = 0;
  for (int a = 0; a < D; ++a) cubes *= part.dims[a] - 1;
  for (const auto& b : part.boxes) sum += b.num_cubes();
  for (const auto& p : part.boxes) {
    for (const auto& q : part.boxes) {
      if (&p < &q && p.Overlaps(q)) return false;
    }
  }
  return sum == cubes;
}

}  // namespace ariso::testing
