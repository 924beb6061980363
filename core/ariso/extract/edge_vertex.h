// Where an isosurface vertex sits on a grid edge and its normal; shared by
// full-resolution extraction and extraction from contracted elements so both
// place vertices by the same rule.
//
//   const double t = EdgeInterpolant(f0, f1, iso);    // from the f0 end
//   Point<3> n = BlendNormal<3>(Gradient<3>(value, dims, strides, p0, i0),
//                               Gradient<3>(value, dims, strides, p1, i1), t);
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "ariso/base/mesh.h"

namespace ariso {

// The crossing of `iso` between end values f0 and f1, as a fraction from the
// f0 end; the midpoint when an end is NaN or infinite.
inline double EdgeInterpolant(double f0, double f1, double iso) {
  const double t = (iso - f0) / (f1 - f0);
  return t >= 0.0 && t <= 1.0 ? t : 0.5;
}

// Central-difference gradient at vertex p (linear index i), one-sided at the
// border; `value(j)` reads the sample at linear index j.
template <int D, class ValueAt>
std::array<double, D> Gradient(const ValueAt& value, const std::array<int64_t, D>& dims,
                               const std::array<int64_t, D>& strides, const std::array<int64_t, D>& p, int64_t i) {
  std::array<double, D> g{};
  for (int a = 0; a < D; ++a) {
    const bool lo = p[a] > 0, hi = p[a] + 1 < dims[a];
    if (!lo && !hi) continue;
    const double f_hi = value(hi ? i + strides[a] : i);
    const double f_lo = value(lo ? i - strides[a] : i);
    g[a] = (f_hi - f_lo) / ((lo && hi) ? 2.0 : 1.0);
  }
  return g;
}

// Unit normal against the gradient blended from two ends; 0 where flat.
template <int D>
Point<D> BlendNormal(const std::array<double, D>& g0, const std::array<double, D>& g1, double t) {
  std::array<double, D> g{};
  double len = 0;
  for (int k = 0; k < D; ++k) {
    g[k] = (1 - t) * g0[k] + t * g1[k];
    len += g[k] * g[k];
  }
  len = std::sqrt(len);
  Point<D> n{};
  for (int k = 0; k < D; ++k) n[k] = len > 0 ? static_cast<float>(-g[k] / len) : 0.0f;
  return n;
}

}  // namespace ariso
