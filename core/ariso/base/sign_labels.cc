#include "ariso/base/sign_labels.h"

#include <cmath>
#include <limits>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

// `v > threshold` for samples of type T, with the comparison done in T where
// that is exact (integers compare against floor(threshold), clamped).
template <class T>
struct AboveThreshold {
  explicit AboveThreshold(double threshold) {
    if constexpr (std::is_integral_v<T>) {
      const double f = std::floor(threshold);
      always = f < static_cast<double>(std::numeric_limits<T>::min());
      never = f >= static_cast<double>(std::numeric_limits<T>::max());
      cut = always || never ? T{0} : static_cast<T>(f);
    } else {
      cut = threshold;
    }
  }
  bool operator()(T v) const {
    if constexpr (std::is_integral_v<T>) {
      return always || (!never && v > cut);
    } else {
      return static_cast<double>(v) > cut;
    }
  }
  std::conditional_t<std::is_integral_v<T>, T, double> cut;
  bool always = false;
  bool never = false;
};

}  // namespace

template <int D>
absl::StatusOr<SignLabels<D>> ComputeSignLabels(const Grid<D>& grid, double threshold, const Monitor* monitor) {
  SignLabels<D> labels;
  labels.dims = grid.dims;
  const int64_t nx = grid.dims[0];
  labels.words_per_row = (nx + 63) / 64;
  const int64_t rows = labels.num_rows();
  labels.bits.assign(static_cast<size_t>(rows * labels.words_per_row), 0);
  grid.Visit([&](const auto& samples) {
    using T = typename std::decay_t<decltype(samples)>::value_type;
    const AboveThreshold<T> above(threshold);
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, rows, 64), [&](const tbb::blocked_range<int64_t>& range) {
      if (monitor != nullptr && monitor->Cancelled()) return;
      for (int64_t r = range.begin(); r != range.end(); ++r) {
        const T* v = samples.data() + r * nx;
        uint64_t* out = labels.bits.data() + r * labels.words_per_row;
        for (int64_t w = 0; w < labels.words_per_row; ++w) {
          const int64_t begin = w * 64, end = std::min(nx, begin + 64);
          uint64_t word = 0;
          for (int64_t x = begin; x < end; ++x) word |= static_cast<uint64_t>(above(v[x])) << (x - begin);
          out[w] = word;
        }
      }
    });
  });
  ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "sign labels"));
  return labels;
}

template absl::StatusOr<SignLabels<3>> ComputeSignLabels<3>(const Grid<3>&, double, const Monitor*);
template absl::StatusOr<SignLabels<4>> ComputeSignLabels<4>(const Grid<4>&, double, const Monitor*);

}  // namespace ariso
