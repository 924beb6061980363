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
#include <memory>
#include <vector>

#include <tbb/parallel_for.h>

#include "ariso/box.h"
#include "ariso/monitor.h"

namespace ariso {

template <int D>
class BoxIndex {
 public:
  // Filling the index takes long on large grids (67 M cubes): it is filled
  // in parallel slices and, with a monitor, stops early, incomplete, when
  // the monitor cancels (the caller checks the monitor).
  explicit BoxIndex(const std::array<int64_t, D>& dims, const Monitor* monitor = nullptr) : dims_(dims) {
    int64_t n = 1;
    for (int a = 0; a < D; ++a) {
      cubes_[a] = std::max<int64_t>(dims[a] - 1, 0);
      stride_[a] = n;
      n *= cubes_[a];
    }
    owner_.reset(new int32_t[static_cast<size_t>(n)]);  // filled below
    constexpr int64_t kSlice = int64_t{1} << 20;
    tbb::parallel_for(int64_t{0}, (n + kSlice - 1) / kSlice, [&](int64_t k) {
      if (IsCancelled(monitor)) return;
      std::fill(&owner_[k * kSlice], &owner_[std::min(n, (k + 1) * kSlice)], -1);
    });
  }

  const std::array<int64_t, D>& dims() const { return dims_; }

  // Names `id` (-1: none) as the owner of every cube of `box`.
  void Assign(const Box<D>& box, int32_t id) {
    // One x-run of cubes per row of the box.
    const auto run = static_cast<size_t>(box.size(0));
    Coord<D> c = box.lo;
    while (true) {
      std::fill_n(&owner_[Linear(c)], run, id);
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
  // Owner of cube d of the 2^D cubes around vertex v (bit a of d: the cube
  // below v along axis a), or -1 outside the grid.
  int32_t OwnerAround(const Coord<D>& v, int d) const {
    Coord<D> c = v;
    for (int a = 0; a < D; ++a) c[a] -= d >> a & 1;
    return Owner(c);
  }
  // The distinct boxes having vertex v in their closure (up to 2^D), in
  // increasing id order; returns their count.
  int BoxesAt(const Coord<D>& v, std::array<int32_t, (1 << D)>& out) const {
    int n = 0;
    for (int d = 0; d < (1 << D); ++d) {
      const int32_t id = OwnerAround(v, d);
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
    auto add = [&](int32_t id) {
      // Runs along x, and the two x-ends of a row, repeat ids: the last
      // few are skipped at once, the rest by the sort below.
      if (id < 0 || id == self) return;
      for (size_t k = out.size(), seen = 0; k > 0 && seen < 4; --k, ++seen) {
        if (out[k - 1] == id) return;
      }
      out.push_back(id);
    };
    const int64_t x0 = std::max<int64_t>(box.lo[0] - 1, 0), x1 = std::min<int64_t>(box.hi[0], cubes_[0] - 1);
    // Rows along x of the shell one cube thick around the box.
    std::array<int64_t, D> c{};
    for (int a = 1; a < D; ++a) c[a] = box.lo[a] - 1;
    while (true) {
      bool valid = true, interior = true;
      int64_t row = 0;
      for (int a = 1; a < D; ++a) {
        valid &= c[a] >= 0 && c[a] < cubes_[a];
        interior &= c[a] >= box.lo[a] && c[a] < box.hi[a];
        row += c[a] * stride_[a];
      }
      if (valid && interior) {  // only the two cubes beyond the box's x ends
        if (box.lo[0] >= 1) add(owner_[static_cast<size_t>(row + box.lo[0] - 1)]);
        if (box.hi[0] < cubes_[0]) add(owner_[static_cast<size_t>(row + box.hi[0])]);
      } else if (valid) {
        for (int64_t x = x0; x <= x1; ++x) add(owner_[static_cast<size_t>(row + x)]);
      }
      int a = 1;
      while (a < D && c[a] == box.hi[a]) {
        c[a] = box.lo[a] - 1;
        ++a;
      }
      if (a == D) break;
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
  std::unique_ptr<int32_t[]> owner_;
};

}  // namespace ariso
