// A mesh's positions in world units (origin + spacing * index position), its
// bounding box, and the power-of-two step the encoders quantize to.
//
//   const auto [lo, hi] = PositionBounds(mesh);          // world units
//   const Point<3> w = ToWorld(mesh, mesh.positions[0]);
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "ariso/base/mesh.h"

namespace ariso {

// World coordinates of a position of `mesh`.
template <int D>
Point<D> ToWorld(const Mesh<D>& mesh, const std::type_identity_t<Point<D>>& p) {
  Point<D> w;
  for (int a = 0; a < D; ++a) {
    w[a] = static_cast<float>(mesh.origin[a] + mesh.spacing[a] * static_cast<double>(p[a]));
  }
  return w;
}

// The bounding box of a mesh's positions, per axis, in world coordinates
// (or index units with world = false); lo > hi (infinities) for no points.
template <int D>
struct PositionBox {
  std::array<double, D> lo, hi;
};
template <int D>
PositionBox<D> PositionBounds(const Mesh<D>& mesh, bool world = true) {
  PositionBox<D> box;
  box.lo.fill(std::numeric_limits<double>::infinity());
  box.hi.fill(-std::numeric_limits<double>::infinity());
  for (const Point<D>& q : mesh.positions) {
    const Point<D> p = world ? ToWorld(mesh, q) : q;
    for (int a = 0; a < D; ++a) {
      box.lo[a] = std::min<double>(box.lo[a], p[a]);
      box.hi[a] = std::max<double>(box.hi[a], p[a]);
    }
  }
  return box;
}

// The exponent e of the smallest power of two 2^e >= x (x > 0 and finite):
// the grid-aligned quantization step of the .drc and .tet encoders.
inline int PowerOfTwoExponentAtLeast(double x) {
  int e = static_cast<int>(std::floor(std::log2(x)));
  while (std::ldexp(1.0, e) < x) ++e;  // log2 may round either way
  while (std::ldexp(1.0, e - 1) >= x) --e;
  return e;
}

// A unit normal in index space mapped to world space (divide by spacing,
// renormalize). A zero normal stays zero.
inline Point<3> NormalToWorld(const Mesh<3>& mesh, const Point<3>& n) {
  double v[3], len2 = 0;
  for (int a = 0; a < 3; ++a) {
    v[a] = static_cast<double>(n[a]) / mesh.spacing[a];
    len2 += v[a] * v[a];
  }
  const double inv = len2 > 0 ? 1.0 / std::sqrt(len2) : 0.0;
  return {static_cast<float>(v[0] * inv), static_cast<float>(v[1] * inv), static_cast<float>(v[2] * inv)};
}

}  // namespace ariso
