// Exact integer geometry for the table generator and the table tests:
// points with int64 coordinates, differences, dot products, determinants.
//
//   IPoint<3> d = Sub<3>(p, q);
//   int64_t volume6 = Det<3>({{Sub<3>(b, a), Sub<3>(c, a), Sub<3>(e, a)}});
#pragma once

#include <array>
#include <cstdint>

namespace ariso::tablegen {

template <int D>
using IPoint = std::array<int64_t, D>;

// Determinant by cofactor expansion along the first row (N <= 4 here).
template <int N>
int64_t Det(std::array<std::array<int64_t, N>, N> m) {
  if constexpr (N == 1) {
    return m[0][0];
  } else {
    int64_t sum = 0;
    for (int col = 0; col < N; ++col) {
      std::array<std::array<int64_t, N - 1>, N - 1> minor{};
      for (int r = 1; r < N; ++r) {
        for (int c = 0, k = 0; c < N; ++c) {
          if (c != col) minor[r - 1][k++] = m[r][c];
        }
      }
      const int64_t term = m[0][col] * Det<N - 1>(minor);
      sum += (col % 2 == 0) ? term : -term;
    }
    return sum;
  }
}

template <int D>
IPoint<D> Sub(const IPoint<D>& a, const IPoint<D>& b) {
  IPoint<D> r{};
  for (int i = 0; i < D; ++i) r[i] = a[i] - b[i];
  return r;
}

template <int D>
int64_t Dot(const IPoint<D>& a, const IPoint<D>& b) {
  int64_t s = 0;
  for (int i = 0; i < D; ++i) s += a[i] * b[i];
  return s;
}

}  // namespace ariso::tablegen
