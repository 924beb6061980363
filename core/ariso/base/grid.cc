#include "ariso/base/grid.h"

#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"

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

template absl::StatusOr<Grid<3>> MakeGrid<3>(const std::array<int64_t, 3>&, Samples, const std::array<double, 3>&,
                                             const std::array<double, 3>&);
template absl::StatusOr<Grid<4>> MakeGrid<4>(const std::array<int64_t, 4>&, Samples, const std::array<double, 4>&,
                                             const std::array<double, 4>&);

}  // namespace ariso
