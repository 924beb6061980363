#include "ariso/adaptive/monotonicity.h"

#include <bit>

namespace ariso {
namespace {

// Up/down bits of one axis and threshold t (0 = lo, 1 = hi) in face flags.
inline FaceFlags EdgeBits(bool up, bool down, int axis, int t) {
  return (static_cast<FaceFlags>(up) | static_cast<FaceFlags>(down) << 1) << (4 * axis + 2 * t);
}

// 64 labels of global row `row` starting at x.
template <int D>
uint64_t Window(const SignLabels<D>& labels, int64_t row, int64_t x) {
  const uint64_t* r = labels.row(row);
  const int64_t w = x / 64, off = x % 64;
  uint64_t word = r[w] >> off;
  if (off != 0 && w + 1 < labels.words_per_row) word |= r[w + 1] << (64 - off);
  return word;
}

}  // namespace

template <int D>
std::array<int64_t, D - 1> BlockMonotonicity<D>::RowCoords(int r) const {
  std::array<int64_t, D - 1> q{};
  for (int a = 1; a < D; ++a) {
    q[a - 1] = origin_[a] + r % (extent_[a] + 1);
    r /= extent_[a] + 1;
  }
  return q;
}

template <int D>
void BlockMonotonicity<D>::Load(const BandFlags<D>& flags, const Coord<D>& origin, int block) {
  origin_ = origin;
  block_ = block;
  levels_ = std::countr_zero(static_cast<unsigned>(block));
  for (int a = 0; a < D; ++a) {
    extent_[a] = static_cast<int>(std::min<int64_t>(block, flags.lo.dims[a] - 1 - origin[a]));
  }
  int rows = 1;
  for (int a = 1; a < D; ++a) {
    row_stride_[a] = rows;
    rows *= extent_[a] + 1;
  }
  // The block's x-rows as words, for both thresholds.
  const SignLabels<D>* labels[2] = {&flags.lo, &flags.labels_hi()};
  for (int t = 0; t < 2; ++t) {
    words_[t].resize(static_cast<size_t>(rows));
    for (int r = 0; r < rows; ++r) {
      words_[t][static_cast<size_t>(r)] = Window(*labels[t], labels[t]->RowIndex(RowCoords(r)), origin[0]);
    }
  }

  // No edge of the block changes sign for either threshold: every box in it
  // has flags 0, and no table is needed.
  const uint64_t row_mask = LowBits(extent_[0] + 1);
  bool uniform = true;
  for (int t = 0; t < 2 && uniform; ++t) {
    const uint64_t first = words_[t][0] & row_mask;
    uniform = first == 0 || first == row_mask;
    for (int r = 1; r < rows && uniform; ++r) uniform = (words_[t][static_cast<size_t>(r)] & row_mask) == first;
  }
  table_ = uniform ? Table::kZero : Table::kLater;
}

template <int D>
FaceFlags BlockMonotonicity<D>::BoxFlags(const Box<D>& box) {
  if (table_ == Table::kZero) return 0;
  std::array<int, D> lo{}, hi{};
  bool whole = true;
  for (int a = 0; a < D; ++a) {
    lo[a] = box.lo[a] - origin_[a];
    hi[a] = box.hi[a] - origin_[a];
    whole &= lo[a] == 0 && hi[a] == extent_[a];
  }
  // The block itself, or any box after HasMPFlipped: from the rows.
  if (table_ == Table::kRows || (table_ == Table::kLater && whole)) return ScanFlags(lo, hi);
  if (table_ == Table::kLater) BuildTable();
  return flags_[TableIndex(box)];
}

template <int D>
void BlockMonotonicity<D>::BuildTable() {
  table_ = Table::kBuilt;
  const int block = block_;
  per_axis_ = 2 * block - 1;
  level_offset_[0] = 0;
  for (int l = 1; l <= levels_; ++l) level_offset_[l] = level_offset_[l - 1] + (block >> (l - 1));
  size_t entries = 1;
  for (int a = 0; a < D; ++a) entries *= static_cast<size_t>(per_axis_);
  flags_.resize(entries);  // every entry inside the grid is written below

  // Unit cubes: the OR over their edges, a cube row at a time.
  const uint64_t cube_mask = LowBits(extent_[0]);
  int cube_rows = 1;
  for (int a = 1; a < D; ++a) cube_rows *= extent_[a];
  for (int cr = 0; cr < cube_rows; ++cr) {
    std::array<int, D> c{};
    int rest = cr, row = 0;
    for (int a = 1; a < D; ++a) {
      c[a] = rest % extent_[a];
      rest /= extent_[a];
      row += c[a] * row_stride_[a];
    }
    std::array<uint64_t, 4 * D> bits{};  // [4a + 2t + down]
    for (int t = 0; t < 2; ++t) {
      for (int j = 0; j < (1 << (D - 1)); ++j) {
        int r = row;
        for (int a = 1; a < D; ++a) r += (j >> (a - 1) & 1) * row_stride_[a];
        const uint64_t s = words_[t][static_cast<size_t>(r)], n = s >> 1;
        bits[2 * t] |= ~s & n;
        bits[2 * t + 1] |= s & ~n;
        for (int a = 1; a < D; ++a) {
          if (j >> (a - 1) & 1) continue;
          const uint64_t s2 = words_[t][static_cast<size_t>(r + row_stride_[a])];
          const uint64_t up = ~s & s2, down = s & ~s2;
          bits[4 * a + 2 * t] |= up | up >> 1;
          bits[4 * a + 2 * t + 1] |= down | down >> 1;
        }
      }
    }
    for (auto& b : bits) b &= cube_mask;
    size_t base = 0, step = 1;
    for (int a = 0; a < D; ++a) {
      base += static_cast<size_t>(c[a]) * step;
      step *= static_cast<size_t>(per_axis_);
    }
    for (int x = 0; x < extent_[0]; ++x) {
      FaceFlags f = 0;
      for (int k = 0; k < 4 * D; ++k) f |= static_cast<FaceFlags>(bits[k] >> x & 1) << k;
      flags_[base + static_cast<size_t>(x)] = f;
    }
  }

  // Every larger dyadic box: the OR of its halves along its first axis of
  // size > 1. Per combination of levels, the boxes in x-fastest order; an
  // entry's index and its first half's advance by fixed steps.
  std::array<size_t, D> step{};
  for (int a = 0; a < D; ++a) step[a] = a == 0 ? 1 : step[a - 1] * static_cast<size_t>(per_axis_);
  std::array<int, D> level_end;
  level_end.fill(levels_ + 1);
  ForEachIn(std::array<int, D>{}, level_end, [&](const std::array<int, D>& level) {
    int a0 = 0;
    while (a0 < D && level[a0] == 0) ++a0;
    std::array<int, D> count{};
    bool any = a0 < D;
    size_t index = 0, half = 0;
    for (int a = 0; a < D; ++a) {
      count[a] = extent_[a] >> level[a];
      any &= count[a] > 0;
      index += static_cast<size_t>(level_offset_[level[a]]) * step[a];
      half += static_cast<size_t>(level_offset_[a == a0 ? level[a] - 1 : level[a]]) * step[a];
    }
    if (any) {
      const size_t other = step[a0];  // the second half, next to the first along a0
      // Not ForEachIn: the two offsets advance incrementally, the hot loop of the table.
      std::array<int, D> p{};
      while (true) {
        // One row along x.
        const size_t half_x = a0 == 0 ? 2 : 1;
        for (int x = 0; x < count[0]; ++x) {
          flags_[index + static_cast<size_t>(x)] =
              flags_[half + half_x * static_cast<size_t>(x)] | flags_[half + half_x * static_cast<size_t>(x) + other];
        }
        int a = 1;
        while (a < D && p[a] + 1 == count[a]) {
          index -= static_cast<size_t>(p[a]) * step[a];
          half -= static_cast<size_t>(p[a]) * (a == a0 ? 2 : 1) * step[a];
          p[a] = 0;
          ++a;
        }
        if (a == D) break;
        ++p[a];
        index += step[a];
        half += (a == a0 ? 2 : 1) * step[a];
      }
    }
  });
}

template <int D>
size_t BlockMonotonicity<D>::TableIndex(const Box<D>& box) const {
  size_t index = 0, step = 1;
  for (int a = 0; a < D; ++a) {
    const int l = std::countr_zero(static_cast<unsigned>(box.size(a)));
    index += static_cast<size_t>(level_offset_[l] + ((box.lo[a] - origin_[a]) >> l)) * step;
    step *= static_cast<size_t>(per_axis_);
  }
  return index;
}

template <int D>
FaceFlags BlockMonotonicity<D>::ScanFlags(const std::array<int, D>& lo, const std::array<int, D>& hi) const {
  const uint64_t edge_mask = LowBits(hi[0]) & ~LowBits(lo[0]);
  const uint64_t vertex_mask = LowBits(hi[0] + 1) & ~LowBits(lo[0]);
  std::array<uint64_t, 4 * D> bits{};
  ForEachIn<1>(lo, PastEnd(hi), [&](const std::array<int, D>& q) {  // rows along x
    int r = 0;
    for (int a = 1; a < D; ++a) r += q[a] * row_stride_[a];
    for (int t = 0; t < 2; ++t) {
      const uint64_t s = words_[t][static_cast<size_t>(r)];
      if (hi[0] > lo[0]) {
        const uint64_t n = s >> 1;
        bits[2 * t] |= ~s & n & edge_mask;
        bits[2 * t + 1] |= s & ~n & edge_mask;
      }
      for (int a = 1; a < D; ++a) {
        if (q[a] >= hi[a]) continue;
        const uint64_t s2 = words_[t][static_cast<size_t>(r + row_stride_[a])];
        bits[4 * a + 2 * t] |= ~s & s2 & vertex_mask;
        bits[4 * a + 2 * t + 1] |= s & ~s2 & vertex_mask;
      }
    }
  });
  FaceFlags f = 0;
  for (int k = 0; k < 4 * D; ++k) f |= static_cast<FaceFlags>(bits[k] != 0) << k;
  return f;
}

template <int D>
bool BlockMonotonicity<D>::HasMP(const Box<D>& box) {
  if (BoxFlags(box) == 0) return true;  // no sign change at all
  for (int a = 0; a < D; ++a) {
    box_lo_[a] = box.lo[a] - origin_[a];
    box_hi_[a] = box.hi[a] - origin_[a];
  }
  memo_.fill(-1);
  int full = 0;
  for (int a = D - 1; a >= 0; --a) full = full * 3 + 2;
  return FaceMP(full);
}

template <int D>
bool BlockMonotonicity<D>::HasMPFlipped(const SignLabels<D>& labels, const VertexSet& flips, const Box<D>& box,
                                        int64_t through) {
  origin_ = box.lo;
  table_ = Table::kRows;
  int rows = 1;
  for (int a = 0; a < D; ++a) {
    extent_[a] = box.size(a);
    if (a > 0) {
      row_stride_[a] = rows;
      rows *= extent_[a] + 1;
    }
  }
  words_[0].resize(static_cast<size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const int64_t row = labels.RowIndex(RowCoords(r));
    const int64_t first = row * labels.dims[0] + origin_[0];
    uint64_t flipped = first > through ? 0 : flips.Bits64(first);
    if (first <= through && through - first < 63) flipped &= (uint64_t{2} << (through - first)) - 1;
    words_[0][static_cast<size_t>(r)] = Window(labels, row, origin_[0]) ^ flipped;
  }
  words_[1] = words_[0];
  return HasMP(box);
}

template <int D>
bool BlockMonotonicity<D>::FaceMP(int code) {
  if (memo_[static_cast<size_t>(code)] >= 0) return memo_[static_cast<size_t>(code)];
  std::array<int, D> lo{}, hi{}, digit{};
  bool all_free = true, any_free = false;
  for (int a = 0, c = code; a < D; ++a, c /= 3) {
    digit[a] = c % 3;
    lo[a] = digit[a] == 1 ? box_hi_[a] : box_lo_[a];
    hi[a] = digit[a] == 0 ? box_lo_[a] : box_hi_[a];
    all_free &= digit[a] == 2;
    any_free |= digit[a] == 2;
  }
  bool mp = !any_free;
  if (any_free) {
    Box<D> box;
    for (int a = 0; a < D; ++a) {
      box.lo[a] = lo[a] + origin_[a];
      box.hi[a] = hi[a] + origin_[a];
    }
    const FaceFlags flags = all_free ? BoxFlags(box) : ScanFlags(lo, hi);
    for (int a = 0, p = 1; a < D && !mp; ++a, p *= 3) {
      if (digit[a] != 2 || !Monotonic(flags, a)) continue;
      mp = flags == 0 || (FaceMP(code - 2 * p) && FaceMP(code - p));
    }
  }
  memo_[static_cast<size_t>(code)] = static_cast<int8_t>(mp);
  return mp;
}

namespace {

// The flags of the face from `lo` to `hi`, edge by edge; label(t, p) is the
// sign of vertex p for threshold t < `thresholds` (0: lo, 1: hi; with one,
// the hi bits stay 0, which Monotonic reads alike).
template <int D, class Label>
FaceFlags FaceFlagsOf(const Coord<D>& lo, const Coord<D>& hi, int thresholds, const Label& label) {
  FaceFlags f = 0;
  ForEachIn(lo, PastEnd(hi), [&](const Coord<D>& p) {
    for (int a = 0; a < D; ++a) {
      if (p[a] >= hi[a]) continue;
      Coord<D> p1 = p;
      ++p1[a];
      for (int t = 0; t < thresholds; ++t) {
        const bool s0 = label(t, p), s1 = label(t, p1);
        f |= EdgeBits(!s0 && s1, s0 && !s1, a, t);
      }
    }
  });
  return f;
}

// MP by the definition, from the flags that flags_of(lo, hi) gives a face.
template <int D, class Flags>
bool HasMPOf(const Coord<D>& lo, const Coord<D>& hi, const Flags& flags_of) {
  const FaceFlags f = flags_of(lo, hi);
  bool any_free = false;
  for (int a = 0; a < D; ++a) {
    if (hi[a] == lo[a]) continue;
    any_free = true;
    if (!Monotonic(f, a)) continue;
    Coord<D> low_hi = hi, high_lo = lo;
    low_hi[a] = lo[a];
    high_lo[a] = hi[a];
    if (HasMPOf<D>(lo, low_hi, flags_of) && HasMPOf<D>(high_lo, hi, flags_of)) return true;
  }
  return !any_free;
}

}  // namespace

template <int D>
FaceFlags ReferenceFaceFlags(const BandFlags<D>& flags, const Coord<D>& lo, const Coord<D>& hi) {
  const SignLabels<D>* labels[2] = {&flags.lo, &flags.labels_hi()};
  return FaceFlagsOf<D>(lo, hi, 2, [&](int t, const Coord<D>& p) {
    std::array<int64_t, D - 1> q{};
    for (int a = 1; a < D; ++a) q[a - 1] = p[a];
    return labels[t]->Get(labels[t]->RowIndex(q), p[0]);
  });
}

template <int D>
bool ReferenceHasMP(const BandFlags<D>& flags, const Coord<D>& lo, const Coord<D>& hi) {
  return HasMPOf<D>(lo, hi, [&](const Coord<D>& l, const Coord<D>& h) { return ReferenceFaceFlags<D>(flags, l, h); });
}

template <int D>
bool HasMPWith(const Coord<D>& lo, const Coord<D>& hi, absl::FunctionRef<bool(const Coord<D>&)> plus) {
  return HasMPOf<D>(lo, hi, [&](const Coord<D>& l, const Coord<D>& h) {
    return FaceFlagsOf<D>(l, h, 1, [&](int, const Coord<D>& p) { return plus(p); });
  });
}

template class BlockMonotonicity<3>;
template class BlockMonotonicity<4>;
template FaceFlags ReferenceFaceFlags<3>(const BandFlags<3>&, const Coord<3>&, const Coord<3>&);
template FaceFlags ReferenceFaceFlags<4>(const BandFlags<4>&, const Coord<4>&, const Coord<4>&);
template bool ReferenceHasMP<3>(const BandFlags<3>&, const Coord<3>&, const Coord<3>&);
template bool ReferenceHasMP<4>(const BandFlags<4>&, const Coord<4>&, const Coord<4>&);
template bool HasMPWith<3>(const Coord<3>&, const Coord<3>&, absl::FunctionRef<bool(const Coord<3>&)>);
template bool HasMPWith<4>(const Coord<4>&, const Coord<4>&, absl::FunctionRef<bool(const Coord<4>&)>);

}  // namespace ariso
