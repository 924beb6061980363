// Sign labels: one bit per grid vertex, set when the vertex is `+` (its value
// is greater than the threshold; equal counts as `-`, as does NaN).
//
// Bits are stored per x-row (all vertices with the same coordinates on axes
// 1..D-1), each row padded to whole 64-bit words; bit x % 64 of word x / 64 is
// vertex x. Padding bits are 0. Cost: 1 bit per vertex plus < 8 bytes of
// padding per row (~0.13 bytes per vertex for rows of >= 64 vertices).
//
//   SignLabels<3> labels = ComputeSignLabels(grid, 1150.0);
//   bool plus = labels.Get(labels.RowIndex({y, z}), x);
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"

namespace ariso {

// The k lowest bits of a label word set (k in 0..64).
inline uint64_t LowBits(int k) { return k >= 64 ? ~uint64_t{0} : (uint64_t{1} << k) - 1; }

template <int D>
struct SignLabels {
  std::array<int64_t, D> dims{};
  int64_t words_per_row = 0;
  std::vector<uint64_t> bits;

  int64_t num_rows() const {
    int64_t n = 1;
    for (int a = 1; a < D; ++a) n *= dims[a];
    return n;
  }
  // Row of the vertices whose coordinates on axes 1..D-1 are `p`.
  int64_t RowIndex(const std::array<int64_t, D - 1>& p) const {
    int64_t r = 0;
    for (int a = D - 1; a >= 1; --a) r = r * dims[a] + p[a - 1];
    return r;
  }
  const uint64_t* row(int64_t r) const { return bits.data() + r * words_per_row; }
  bool Get(int64_t r, int64_t x) const { return (row(r)[x >> 6] >> (x & 63)) & 1; }
  // The label of grid vertex v, by linear id (x fastest).
  bool AtVertex(int64_t v) const { return Get(v / dims[0], v % dims[0]); }
  size_t memory_bytes() const { return bits.size() * sizeof(uint64_t); }
};

// Labels `value > threshold`. Parallel over rows (TBB); the result does not
// depend on the thread count. `threshold` must be finite. Cancelled when
// the monitor asks.
template <int D>
absl::StatusOr<SignLabels<D>> ComputeSignLabels(const Grid<D>& grid, double threshold,
                                                const Monitor* monitor = nullptr);

}  // namespace ariso
