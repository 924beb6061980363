// The one grid indexer: linear ids of grid points (x fastest, as
// Grid::Index) and back, and the walk over the points of a box. Every loop
// over the points of a box or a grid goes through ForEachIn.
//
//   const int64_t id = LinearId(dims, c);               // c: std::array<int32_t or int64_t, D>
//   const auto c = CoordsOf<int32_t>(dims, id);
//   ForEachIn(box.lo, box.hi, [&](const Coord<3>& c) { ... });   // lo <= c < hi, x fastest
//   ForEachIn<1>(lo, hi, [&](const auto& row) { ... });         // rows: axes 1.., the caller walks x
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ariso {

template <class T, size_t D>
int64_t LinearId(const std::array<int64_t, D>& dims, const std::array<T, D>& c) {
  int64_t id = 0, stride = 1;
  for (size_t a = 0; a < D; ++a) {
    id += static_cast<int64_t>(c[a]) * stride;
    stride *= dims[a];
  }
  return id;
}

template <class T, size_t D>
std::array<T, D> CoordsOf(const std::array<int64_t, D>& dims, int64_t id) {
  std::array<T, D> c{};
  for (size_t a = 0; a < D; ++a) {
    c[a] = static_cast<T>(id % dims[a]);
    id /= dims[a];
  }
  return c;
}

// The coordinates of row `row` (rows along x, numbered x fastest over the
// other axes), with x = 0.
template <class T, size_t D>
std::array<T, D> RowCoordsOf(std::array<int64_t, D> dims, int64_t row) {
  dims[0] = 1;
  return CoordsOf<T>(dims, row);
}

// Calls f(c) for every c with lo[a] <= c[a] < hi[a] on the axes a >= First,
// axis First fastest; below First c[a] = lo[a] (a caller that walks rows
// along x itself passes First = 1). Nothing when a range is empty.
template <int First = 0, class T, size_t D, class F>
void ForEachIn(const std::array<T, D>& lo, const std::array<T, D>& hi, F&& f) {
  for (size_t a = First; a < D; ++a) {
    if (lo[a] >= hi[a]) return;
  }
  std::array<T, D> c = lo;
  while (true) {
    f(static_cast<const std::array<T, D>&>(c));
    size_t a = First;
    while (a < D && ++c[a] >= hi[a]) {
      c[a] = lo[a];
      ++a;
    }
    if (a == D) return;
  }
}

// [lo, hi] inclusive as the exclusive upper bound ForEachIn takes.
template <class T, size_t D>
std::array<T, D> PastEnd(std::array<T, D> hi) {
  for (T& v : hi) ++v;
  return hi;
}

}  // namespace ariso
