// The monotonicity property (MP) of boxes (docs/design.md §2.1, the paper's §3).
//
// A k-dimensional box face G has MP when k = 0, or G is monotonic along one
// of its axes a (band_flags.h) and both facets of G perpendicular to a have
// MP. An MP box's isosurface, for any threshold it was tested with, is a
// (d-1)-ball, so its cubes can be replaced by the box (no band: topology is
// kept).
//
// BlockMonotonicity answers MP for the dyadic boxes inside one aligned block
// of side `block` (a power of two, at most kMaxBlock) and is what the
// partition uses. Load() reads the block's labels once as one 64-bit word
// per x-row and threshold. The first box other than the whole block that
// needs its flags builds the table: the flags of every unit cube from the
// words, then of every dyadic box in the block bottom-up, each the OR of its
// two halves (the whole block's come from its rows). HasMP() takes the
// box's own flags and checks its faces (of every dimension, each at most
// once) from the original grid edges, as the paper does, with word
// operations over the face's rows. A block without any sign change (most of
// a volume, away from the surface) costs only the reading of its rows.
//
// Cost per block, reused by the caller for every block: (2*block - 1)^D
// entries of 4 bytes (56 KB in 4D at block 8, 3.6 MB at block 16) plus
// 16 bytes per x-row of the block. Time: O(1) word operations per cube for
// Load(); HasMP() on a box is O(rows of its faces) word operations, and O(1)
// for a box without sign changes (its flags are 0).
//
//   BlockMonotonicity<3> mono;
//   mono.Load(flags, {8, 0, 16}, 8);
//   bool mp = mono.HasMP(Box<3>{{8, 0, 16}, {12, 4, 20}});
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "absl/functional/function_ref.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/base/box.h"
#include "ariso/base/vertex_set.h"

namespace ariso {

inline constexpr int kMaxBlock = 32;

template <int D>
class BlockMonotonicity {
 public:
  // `origin` is the block's lowest vertex (a multiple of `block` on every
  // axis). The block is cut where the grid ends.
  void Load(const BandFlags<D>& flags, const Coord<D>& origin, int block);

  // Cubes of the block inside the grid, per axis.
  const std::array<int, D>& extent() const { return extent_; }
  // Flags of a dyadic box inside the loaded block (global coordinates).
  FaceFlags BoxFlags(const Box<D>& box);
  // MP of a dyadic box inside the loaded block.
  bool HasMP(const Box<D>& box);

  // MP of any box inside the grid (sides up to 63 cubes) for one
  // threshold's `labels` with the vertices of `flips` flipped, from the
  // box's own rows (no block is loaded; the next HasMP needs a Load). For
  // the moves conform.h lets change a sign. O(rows of its faces) word
  // operations. Flips of vertices with linear ids above `through` are left
  // out.
  bool HasMPFlipped(const SignLabels<D>& labels, const VertexSet& flips, const Box<D>& box,
                    int64_t through = std::numeric_limits<int64_t>::max());

 private:
  // The grid coordinates (axes 1..D-1) of local row r of the loaded rows.
  std::array<int64_t, D - 1> RowCoords(int r) const;
  size_t TableIndex(const Box<D>& box) const;
  void BuildTable();
  FaceFlags ScanFlags(const std::array<int, D>& lo, const std::array<int, D>& hi) const;
  bool FaceMP(int code);

  Coord<D> origin_{};
  int block_ = 1;
  int levels_ = 0;  // log2(block)
  std::array<int, D> extent_{};
  // Where box flags come from. kZero: no grid edge of the block changes
  // sign for either threshold; kRows: the rows (after HasMPFlipped); kLater:
  // the rows for the whole block, the table (built then) for the others;
  // kBuilt: the table of the block's dyadic boxes.
  enum class Table { kZero, kRows, kLater, kBuilt } table_ = Table::kRows;
  std::array<int, D> row_stride_{};  // local row index step per axis (axis 0 unused)
  int per_axis_ = 1;                 // table entries per axis: 2 * block - 1
  std::array<int, 8> level_offset_{};
  std::vector<uint64_t> words_[2];  // labels of the block's x-rows, lo and hi, bit x = origin x + x
  std::vector<FaceFlags> flags_;
  // Face memo of the box under test: per axis 0 = low facet, 1 = high facet, 2 = full.
  std::array<int, D> box_lo_{}, box_hi_{};
  std::array<int8_t, 81> memo_{};
};

// The definition itself, edge by edge; slow, for tests. The face runs from
// `lo` to `hi` (lo[a] <= hi[a], equal on the axes it does not span).
template <int D>
FaceFlags ReferenceFaceFlags(const BandFlags<D>& flags, const Coord<D>& lo, const Coord<D>& hi);
template <int D>
bool ReferenceHasMP(const BandFlags<D>& flags, const Coord<D>& lo, const Coord<D>& hi);

// MP of the face from `lo` to `hi` for one threshold, with the labels that
// `plus` gives (for labellings other than a band's; edge by edge, for boxes
// of a few cubes).
template <int D>
bool HasMPWith(const Coord<D>& lo, const Coord<D>& hi, absl::FunctionRef<bool(const Coord<D>&)> plus);

}  // namespace ariso
