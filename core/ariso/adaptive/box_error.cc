#include "ariso/adaptive/box_error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ariso {

template <int D>
BoxError<D>::BoxError(const Grid<D>& grid, const ValueOverlay& overlay, const Band& band)
    : grid_(grid), overlay_(overlay), band_(band) {
  const double range = grid.range.max - grid.range.min;
  flat_ = std::isfinite(range) && range > 0 ? 1e-6 * range : std::numeric_limits<double>::min();
}

template <int D>
double BoxError<D>::Value(const Coord<D>& p) const {
  return overlay_.Value(grid_, VertexId<D>(grid_.dims, p));
}

template <int D>
double BoxError<D>::GradientLength(const Coord<D>& p) const {
  double sum = 0;
  for (int a = 0; a < D; ++a) {
    Coord<D> lo = p, hi = p;
    if (lo[a] > 0) --lo[a];
    if (hi[a] + 1 < grid_.dims[a]) ++hi[a];
    if (lo[a] == hi[a]) continue;
    const double g = (Value(hi) - Value(lo)) / (hi[a] - lo[a]);
    sum += g * g;
  }
  return std::sqrt(sum);
}

template <int D>
double BoxError<D>::Estimate(const Box<D>& box) const {
  constexpr int kCorners = 1 << D;
  std::array<double, kCorners> corner{};
  for (int c = 0; c < kCorners; ++c) corner[static_cast<size_t>(c)] = Value(box.corner(c));
  double worst = 0;
  ForEachIn(box.lo, PastEnd(box.hi), [&](const Coord<D>& v) {
    // The multilinear interpolant and its gradient at v.
    std::array<double, D> u{};
    for (int a = 0; a < D; ++a) u[a] = static_cast<double>(v[a] - box.lo[a]) / box.size(a);
    double coarse = 0;
    std::array<double, D> grad{};
    for (int c = 0; c < kCorners; ++c) {
      double w = 1;
      std::array<double, D> dw{};
      dw.fill(1);
      for (int a = 0; a < D; ++a) {
        const bool high = (c >> a & 1) != 0;
        const double f = high ? u[a] : 1 - u[a];
        w *= f;
        for (int b = 0; b < D; ++b) dw[b] *= b == a ? (high ? 1.0 : -1.0) / box.size(a) : f;
      }
      coarse += w * corner[static_cast<size_t>(c)];
      for (int a = 0; a < D; ++a) grad[a] += dw[a] * corner[static_cast<size_t>(c)];
    }
    double coarse_gradient = 0;
    for (double g : grad) coarse_gradient += g * g;
    coarse_gradient = std::sqrt(coarse_gradient);
    const double fine = Value(v);
    const double fine_gradient = GradientLength(v);
    for (const double t :
         {band_.lo, band_.hi, std::clamp(fine, band_.lo, band_.hi), std::clamp(coarse, band_.lo, band_.hi)}) {
      const double to_fine = fine_gradient > flat_ ? (fine - t) / fine_gradient
                                                   : (fine == t ? 0 : std::numeric_limits<double>::infinity());
      const double to_coarse = coarse_gradient > flat_ ? (coarse - t) / coarse_gradient
                                                       : (coarse == t ? 0 : std::numeric_limits<double>::infinity());
      if (std::abs(to_fine) > 1 && std::abs(to_coarse) > 1) continue;  // near neither surface
      worst =
          std::max(worst, std::isfinite(to_fine) && std::isfinite(to_coarse) ? std::abs(to_fine - to_coarse)
                                                                             : std::numeric_limits<double>::infinity());
    }
  });
  return worst;
}

template <int D>
double BoxError<D>::MoveError(const Coord<D>& v, const Coord<D>& to) const {
  const double f = Value(v), g = GradientLength(v), other = Value(to);
  // The isovalues t in the band with f > t >= other or other > t >= f.
  const double lo = std::max(band_.lo, std::min(f, other)), hi = std::min(band_.hi, std::max(f, other));
  if (lo > hi) return 0;  // the signs agree over the whole band
  if (!(g > flat_)) return std::numeric_limits<double>::infinity();
  return std::max(std::abs(f - lo), std::abs(f - hi)) / g + 1;
}

template class BoxError<3>;
template class BoxError<4>;

}  // namespace ariso
