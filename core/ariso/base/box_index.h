// Point location in a box partition: which box owns each grid cube. Used by
// the conforming steps (balance, preprocess split, contraction) to find a
// box's neighbours and the boxes around a vertex.
//
// Cost, while a conforming step runs (never cached): 8 bytes per aligned
// block of 8^D cubes, plus, for a block that more than one box shares (on a
// smooth field most blocks have one), 1 byte per cube (which of the block's
// boxes owns it; 2 bytes in a block whose standing boxes outgrow the 256
// names a byte holds, about 5 % of the blocks of a noisy MRI with a band)
// and 4 bytes per box ever assigned in it (its id).
//
//   BoxIndex<3> index(partition);         // or: index(dims), then Assign(box, id)
//   int32_t owner = index.Owner({3, 4, 5});   // -1 outside the grid
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "ariso/base/box.h"

namespace ariso {

template <int D>
class BoxIndex {
 public:
  // Aligned blocks of kSide^D cubes: a block owned by one box costs 8 bytes,
  // others 1 or 2 bytes per cube and 4 per box.
  static constexpr int kShift = 3;
  static constexpr int kSide = 1 << kShift;
  static constexpr int64_t kBlockCubes = int64_t{1} << (kShift * D);

  // Every cube owned by none (-1).
  explicit BoxIndex(const std::array<int64_t, D>& dims) : dims_(dims) {
    int64_t n = 1;
    for (int a = 0; a < D; ++a) {
      cubes_[a] = std::max<int64_t>(dims[a] - 1, 0);
      blocks_[a] = (cubes_[a] + kSide - 1) / kSide;
      block_stride_[a] = n;
      n *= blocks_[a];
    }
    uniform_.assign(static_cast<size_t>(n), -1);
    dense_.assign(static_cast<size_t>(n), kUniform);
  }

  // Box i of `partition` owning its cubes.
  explicit BoxIndex(const Partition<D>& partition) : BoxIndex(partition.dims) {
    for (size_t i = 0; i < partition.boxes.size(); ++i) Assign(partition.boxes[i], static_cast<int32_t>(i));
  }

  const std::array<int64_t, D>& dims() const { return dims_; }

  // Names `id` (-1: none) as the owner of every cube of `box`. Not
  // thread-safe.
  void Assign(const Box<D>& box, int32_t id) {
    std::array<int64_t, D> b_lo{}, b_end{};
    for (int a = 0; a < D; ++a) {
      b_lo[a] = box.lo[a] >> kShift;
      b_end[a] = ((box.hi[a] - 1) >> kShift) + 1;
    }
    ForEachIn(b_lo, b_end, [&](const std::array<int64_t, D>& b) { AssignInBlock(b, box, id); });
  }
  // Owner of the cube whose lowest vertex is `c`, or -1 outside the grid.
  int32_t Owner(const Coord<D>& c) const {
    int64_t block = 0, local = 0;
    for (int a = 0; a < D; ++a) {
      if (c[a] < 0 || c[a] >= cubes_[a]) return -1;
      block += (c[a] >> kShift) * block_stride_[a];
      local |= static_cast<int64_t>(c[a] & (kSide - 1)) << (kShift * a);
    }
    return OwnerIn(static_cast<size_t>(block), local);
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

  // Calls f(id) for each box other than `self` owning a cube next to `box`
  // (sharing at least a vertex with it), in no order and some more than
  // once: the callers cope with repeats at less than a sort's cost.
  template <class F>
  void ForEachNeighbour(const Box<D>& box, int32_t self, F&& f) const {
    // Runs along x, and the two x-ends of a row, repeat ids: the last few
    // are skipped at once.
    std::array<int32_t, 4> last;
    last.fill(-1);
    size_t next = 0;
    auto add = [&](int32_t id) {
      if (id < 0 || id == self || id == last[0] || id == last[1] || id == last[2] || id == last[3]) return;
      last[next++ & 3] = id;
      f(id);
    };
    const int32_t x0 = std::max<int32_t>(box.lo[0] - 1, 0);
    const auto x1 = static_cast<int32_t>(std::min<int64_t>(box.hi[0], cubes_[0] - 1));
    // Rows along x of the shell one cube thick around the box.
    Coord<D> shell_lo{}, shell_end{};
    for (int a = 1; a < D; ++a) {
      shell_lo[a] = box.lo[a] - 1;
      shell_end[a] = box.hi[a] + 1;
    }
    ForEachIn<1>(shell_lo, shell_end, [&](const Coord<D>& row) {
      bool valid = true, interior = true;
      int64_t block = 0, local = 0;  // of the row's cube at x = 0
      for (int a = 1; a < D; ++a) {
        valid &= row[a] >= 0 && row[a] < cubes_[a];
        interior &= row[a] >= box.lo[a] && row[a] < box.hi[a];
        block += (row[a] >> kShift) * block_stride_[a];
        local |= static_cast<int64_t>(row[a] & (kSide - 1)) << (kShift * a);
      }
      if (!valid) return;
      // The owner of the row's cube x (inside the grid); `whole`: its block has one.
      bool whole = false;
      const auto owner = [&](int32_t x) {
        const auto b = static_cast<size_t>(block + (x >> kShift));  // block_stride_[0] is 1
        whole = dense_[b] == kUniform;
        return OwnerIn(b, local | (x & (kSide - 1)));
      };
      if (interior) {  // only the two cubes beyond the box's x ends
        if (box.lo[0] > 0) add(owner(box.lo[0] - 1));
        if (box.hi[0] < cubes_[0]) add(owner(box.hi[0]));
        return;
      }
      for (int32_t x = x0; x <= x1;) {  // a block owned by one box is read once
        add(owner(x));
        x = whole ? ((x >> kShift) + 1) << kShift : x + 1;
      }
    });
  }

 private:
  void AssignInBlock(const std::array<int64_t, D>& b, const Box<D>& box, int32_t id) {
    int64_t block = 0;
    bool whole = true;
    std::array<int32_t, D> lo{}, hi{};  // the box's part of the block, local coordinates
    for (int a = 0; a < D; ++a) {
      block += b[a] * block_stride_[a];
      const auto start = static_cast<int32_t>(b[a] << kShift);
      const auto end = static_cast<int32_t>(std::min<int64_t>(start + kSide, cubes_[a]));
      lo[a] = std::max(box.lo[a], start) - start;
      hi[a] = std::min(box.hi[a], end) - start;
      whole &= lo[a] == 0 && hi[a] == end - start;
    }
    int32_t& slot = dense_[static_cast<size_t>(block)];
    if (whole) {
      uniform_[static_cast<size_t>(block)] = id;
      if (slot >= 0) narrow_.Release(slot);
      if (slot < kUniform) wide_.Release(kUniform - 1 - slot);
      slot = kUniform;
      return;
    }
    if (slot == kUniform) {
      slot = narrow_.Take();
      narrow_.ids[static_cast<size_t>(slot)].assign(1, uniform_[static_cast<size_t>(block)]);  // the owner so far
    }
    if (slot >= 0 && !narrow_.MakeRoom(slot)) {  // 256 boxes stand in the block, and one more comes: 2 bytes a cube
      const int32_t w = wide_.Take();
      std::copy_n(narrow_.Cells(slot), kBlockCubes, wide_.Cells(w));
      wide_.ids[static_cast<size_t>(w)] = std::move(narrow_.ids[static_cast<size_t>(slot)]);
      narrow_.Release(slot);
      slot = kUniform - 1 - w;
    }
    const auto fill = [&](auto& slots, int32_t s) {
      const auto cell = slots.Add(s, id);
      auto* cells = slots.Cells(s);
      ForEachIn<1>(lo, hi, [&](const std::array<int32_t, D>& q) {  // rows along x
        int64_t local = 0;
        for (int a = 0; a < D; ++a) local |= static_cast<int64_t>(q[a]) << (kShift * a);
        std::fill_n(cells + local, hi[0] - lo[0], cell);
      });
    };
    if (slot >= 0) {
      fill(narrow_, slot);
      return;
    }
    const int32_t w = kUniform - 1 - slot;
    wide_.MakeRoom(w);  // always: compacted, a block names at most kBlockCubes boxes
    fill(wide_, w);
  }
  // The owner of cube `local` of block `block`.
  int32_t OwnerIn(size_t block, int64_t local) const {
    const int32_t slot = dense_[block];
    if (slot >= 0) return narrow_.Owner(slot, local);
    if (slot == kUniform) return uniform_[block];
    return wide_.Owner(kUniform - 1 - slot, local);
  }

  // The blocks several boxes share, kBlockCubes cells each: a cell names a
  // box by its place in the slot's ids, at most 2^(8 * sizeof(Cell)) of them.
  template <class Cell>
  struct Slots {
    std::vector<Cell> cells;
    std::vector<std::vector<int32_t>> ids;  // per slot: the boxes assigned in its block, in order
    std::vector<int32_t> free;              // slots no block uses

    static constexpr size_t kMost = size_t{std::numeric_limits<Cell>::max()} + 1;
    Cell* Cells(int32_t s) { return cells.data() + s * kBlockCubes; }
    int32_t Owner(int32_t s, int64_t local) const {
      return ids[static_cast<size_t>(s)][cells[static_cast<size_t>(s * kBlockCubes + local)]];
    }
    // A slot with every cell 0 and no ids.
    int32_t Take() {
      int32_t s;
      if (free.empty()) {
        s = static_cast<int32_t>(ids.size());
        ids.emplace_back();
        cells.resize(cells.size() + static_cast<size_t>(kBlockCubes));
      } else {
        s = free.back();
        free.pop_back();
      }
      std::fill_n(Cells(s), kBlockCubes, Cell{0});
      return s;
    }
    void Release(int32_t s) {
      free.push_back(s);
      std::vector<int32_t>().swap(ids[static_cast<size_t>(s)]);
    }
    // Whether slot s can name one more box, dropping the ids no cell names
    // first when it is full.
    bool MakeRoom(int32_t s) {
      if (ids[static_cast<size_t>(s)].size() < kMost) return true;
      Compact(s);
      return ids[static_cast<size_t>(s)].size() < kMost;
    }
    // Adds box `id` to slot s's ids (MakeRoom said there is room), returning
    // the cell value that names it.
    Cell Add(int32_t s, int32_t id) {
      std::vector<int32_t>& list = ids[static_cast<size_t>(s)];
      list.push_back(id);
      return static_cast<Cell>(list.size() - 1);
    }
    // Keeps only the ids that some cell of the block names (those before
    // were assigned over).
    void Compact(int32_t s) {
      std::vector<int32_t>& list = ids[static_cast<size_t>(s)];
      Cell* c = Cells(s);
      std::vector<int32_t> renumber(list.size(), -1);
      std::vector<int32_t> kept;
      for (int64_t k = 0; k < kBlockCubes; ++k) {
        int32_t& to = renumber[c[k]];
        if (to < 0) {
          to = static_cast<int32_t>(kept.size());
          kept.push_back(list[c[k]]);
        }
        c[k] = static_cast<Cell>(to);
      }
      list = std::move(kept);
    }
  };

  std::array<int64_t, D> dims_{};
  std::array<int64_t, D> cubes_{};
  std::array<int64_t, D> blocks_{};
  std::array<int64_t, D> block_stride_{};
  static_assert(kBlockCubes <= 0x10000, "a block's boxes must fit in 2-byte cells");
  // dense_ of a block one box owns; below it, kUniform - 1 - w names wide slot w.
  static constexpr int32_t kUniform = -1;

  std::vector<int32_t> uniform_;  // per block: the owner of its cubes when it has no slot
  std::vector<int32_t> dense_;    // per block: its narrow slot (>= 0), kUniform, or a wide slot
  Slots<uint8_t> narrow_;         // blocks with at most 256 boxes standing
  Slots<uint16_t> wide_;          // the others
};

}  // namespace ariso
