// Point location in a box partition: which box owns each grid cube. Used by
// the conforming steps (balance, preprocess split, contraction) to find a
// box's neighbours and the boxes around a vertex.
//
// Cost: 4 bytes per grid cube while a conforming step runs (never cached).
//
//   BoxIndex<3> index(partition.dims);
//   for (int32_t id = 0; id < n; ++id) index.Assign(boxes[id], id);
//   int32_t owner = index.Owner({3, 4, 5});   // -1 outside the grid
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "ariso/box.h"

namespace ariso {

template <int D>
class BoxIndex {
 public:
  explicit BoxIndex(const std::array<int64_t, D>& dims) : dims_(dims) {
    int64_t n = 1;
    for (int a = 0; a < D; ++a) {
      cubes_[a] = std::max<int64_t>(dims[a] - 1, 0);
      stride_[a] = n;
      n *= cubes_[a];
    }
    owner_.assign(static_cast<size_t>(n), -1);
  }

  const std::array<int64_t, D>& dims() const { return dims_; }

  // Names `id` (-1: none) as the owner of every cube of `box`.
  void Assign(const Box<D>& box, int32_t id) {
    // One x-run of cubes per row of the box.
    const auto run = static_cast<size_t>(box.size(0));
    Coord<D> c = box.lo;
    while (true) {
      std::fill_n(owner_.begin() + Linear(c), run, id);
      int a = 1;
      while (a < D && c[a] + 1 == box.hi[a]) {
        c[a] = box.lo[a];
        ++a;
      }
      if (a == D) return;
      ++c[a];
    }
  }
  // Owner of the cube whose lowest vertex is `c`, or -1 outside the grid.
  int32_t Owner(const Coord<D>& c) const {
    for (int a = 0; a < D; ++a) {
      if (c[a] < 0 || c[a] >= cubes_[a]) return -1;
    }
    return owner_[static_cast<size_t>(Linear(c))];
  }
  // The distinct boxes having vertex v in their closure (up to 2^D), in
  // increasing id order; returns their count.
  int BoxesAt(const Coord<D>& v, std::array<int32_t, (1 << D)>& out) const {
    int n = 0;
    for (int d = 0; d < (1 << D); ++d) {
      Coord<D> c = v;
      for (int a = 0; a < D; ++a) c[a] -= d >> a & 1;
      const int32_t id = Owner(c);
      if (id < 0) continue;
      // Insert in order, skipping duplicates (n <= 2^D: a linear scan is best).
      int k = 0;
      while (k < n && out[k] < id) ++k;
      if (k < n && out[k] == id) continue;
      for (int m = n; m > k; --m) out[m] = out[m - 1];
      out[k] = id;
      ++n;
    }
    return n;
  }

  // The distinct boxes other than `self` owning a cube next to `box` (sharing
  // at least a vertex with it), in increasing id order.
  void Neighbours(const Box<D>& box, int32_t self, std::vector<int32_t>& out) const {
    out.clear();
    Coord<D> c{};
    for (int a = 0; a < D; ++a) c[a] = box.lo[a] - 1;
    while (true) {
      bool inside = true;
      for (int a = 0; a < D && inside; ++a) inside = c[a] >= box.lo[a] && c[a] < box.hi[a];
      if (!inside) {
        const int32_t id = Owner(c);
        if (id >= 0 && id != self && (out.empty() || out.back() != id)) out.push_back(id);
      }
      int a = 0;
      while (a < D && c[a] == box.hi[a]) {
        c[a] = box.lo[a] - 1;
        ++a;
      }
      if (a == D) break;
      // Jump over the interior of the box along axis 0.
      if (a == 0 && c[0] == box.lo[0] - 1) {
        bool interior_row = true;
        for (int b = 1; b < D && interior_row; ++b) interior_row = c[b] >= box.lo[b] && c[b] < box.hi[b];
        if (interior_row) {
          c[0] = box.hi[0];
          continue;
        }
      }
      ++c[a];
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  int64_t Linear(const Coord<D>& c) const {
    int64_t i = 0;
    for (int a = 0; a < D; ++a) i += c[a] * stride_[a];
    return i;
  }

  std::array<int64_t, D> dims_{};
  std::array<int64_t, D> cubes_{};
  std::array<int64_t, D> stride_{};
  std::vector<int32_t> owner_;
};

}  // namespace ariso
