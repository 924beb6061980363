#include "ariso/base/grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"

namespace ariso {

ScalarType SamplesType(const Samples& samples) {
  return std::visit([](const auto& v) { return ScalarTypeOf<typename std::decay_t<decltype(v)>::value_type>(); },
                    samples);
}

size_t SamplesCount(const Samples& samples) {
  return std::visit([](const auto& v) { return v.size(); }, samples);
}

ValueRange ComputeValueRange(const Samples& samples) {
  return std::visit(
      [](const auto& v) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        ValueRange r;
        if (v.empty()) return r;
        if constexpr (std::is_floating_point_v<T>) {
          T lo = std::numeric_limits<T>::infinity(), hi = -lo;
          int64_t bad = 0;
          for (T x : v) {
            if (!std::isfinite(x)) {
              ++bad;
              continue;
            }
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
          }
          r.non_finite = bad;
          if (bad < static_cast<int64_t>(v.size())) {
            r.min = lo;
            r.max = hi;
          }
        } else {
          T lo = v[0], hi = v[0];
          for (T x : v) {
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
          }
          r.min = lo;
          r.max = hi;
        }
        return r;
      },
      samples);
}

absl::StatusOr<int64_t> CheckedVertexCount(const int64_t* dims, int count, int64_t limit) {
  int64_t n = 1;
  for (int a = 0; a < count; ++a) {
    if (dims[a] < 1)
      return absl::InvalidArgumentError(absl::StrCat("size of axis ", a, " is ", dims[a], "; sizes must be >= 1"));
    if (n > limit / dims[a]) {
      return absl::InvalidArgumentError(absl::StrCat("grid of more than ", limit, " vertices is not supported"));
    }
    n *= dims[a];
  }
  return n;
}

template <int D>
absl::StatusOr<Grid<D>> MakeGrid(const std::array<int64_t, D>& dims, Samples samples,
                                 const std::array<double, D>& spacing, const std::array<double, D>& origin) {
  auto count = CheckedVertexCount(dims.data(), D, std::numeric_limits<int64_t>::max());
  if (!count.ok()) return count.status();
  if (static_cast<int64_t>(SamplesCount(samples)) != *count) {
    return absl::InvalidArgumentError(absl::StrCat("grid needs ", *count, " samples, got ", SamplesCount(samples)));
  }
  Grid<D> g;
  g.dims = dims;
  for (int a = 0; a < D; ++a) {
    g.spacing[a] = KnownSpacing(spacing[a]);
    g.origin[a] = KnownOrigin(origin[a]);
  }
  g.range = ComputeValueRange(samples);
  g.samples = std::move(samples);
  return g;
}

template <int D>
absl::StatusOr<Grid<D>> CopyRegion(const Grid<D>& grid, const std::array<int64_t, D>& lo,
                                   const std::array<int64_t, D>& hi) {
  std::array<int64_t, D> dims{};
  std::array<double, D> origin{};
  int64_t count = 1;
  for (int a = 0; a < D; ++a) {
    if (lo[a] < 0 || hi[a] > grid.dims[a] || lo[a] >= hi[a]) {
      return absl::InvalidArgumentError(absl::StrCat("the region ", absl::StrJoin(lo, ","), ":", absl::StrJoin(hi, ","),
                                                     " is empty or outside the grid"));
    }
    dims[a] = hi[a] - lo[a];
    origin[a] = grid.origin[a] + grid.spacing[a] * static_cast<double>(lo[a]);
    count *= dims[a];
  }
  Samples samples = grid.Visit([&](const auto& v) -> Samples {
    using T = typename std::decay_t<decltype(v)>::value_type;
    std::vector<T> out(static_cast<size_t>(count));
    const int64_t rows = count / dims[0];
    for (int64_t r = 0; r < rows; ++r) {
      std::array<int64_t, D> p = lo;
      int64_t rest = r;
      for (int a = 1; a < D; ++a) {
        p[a] += rest % dims[a];
        rest /= dims[a];
      }
      const auto first = v.begin() + grid.Index(p);
      std::copy(first, first + dims[0], out.begin() + r * dims[0]);
    }
    return out;
  });
  ARISO_ASSIGN_OR_RETURN(Grid<D> region, MakeGrid<D>(dims, std::move(samples), grid.spacing, origin));
  region.index_to_world = grid.index_to_world;
  return region;
}

template absl::StatusOr<Grid<3>> MakeGrid<3>(const std::array<int64_t, 3>&, Samples, const std::array<double, 3>&,
                                             const std::array<double, 3>&);
template absl::StatusOr<Grid<4>> MakeGrid<4>(const std::array<int64_t, 4>&, Samples, const std::array<double, 4>&,
                                             const std::array<double, 4>&);

template absl::StatusOr<Grid<3>> CopyRegion<3>(const Grid<3>&, const std::array<int64_t, 3>&,
                                               const std::array<int64_t, 3>&);
template absl::StatusOr<Grid<4>> CopyRegion<4>(const Grid<4>&, const std::array<int64_t, 4>&,
                                               const std::array<int64_t, 4>&);

}  // namespace ariso
